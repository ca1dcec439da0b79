"""The numbers and tables of the book's pages, one module per page (``fishlib.chapters.<page>``).

A chapter's notebook imports its module, draws its figures and glues the module's
``numbers()`` into the prose in one loop; every derived number and every table the page shows
is computed here, with a docstring and a doctest, so that a reviewer reads Python, not notebook
JSON, and no helper is copied from one notebook to another.
"""
