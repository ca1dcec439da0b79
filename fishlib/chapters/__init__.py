"""The numbers and tables of the book's pages, one module per page (``fishlib.chapters.<page>``)."""
