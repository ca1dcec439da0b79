title: "Feeding control for fish growth tracking"
author: "The fishlib authors, after Aljehani, N'Doye and Laleg-Kirati"
copyright: "2026"
only_build_toc_files: true
exclude_patterns: [_build, .venv, .mathjax, .pytest_cache, .hypothesis, "**.ipynb_checkpoints", README.md, tests, benchmarks, data, tools]

execute:
  # jupyter-cache (in _build/.jupyter_cache) keys a notebook by its code cells only; the
  # Makefile clears it whenever fishlib/, data/ or the pinned packages change (book-inputs),
  # and nbval fills it with the notebooks it executed, so `make test` runs each notebook once.
  execute_notebooks: cache
  timeout: 600
  allow_errors: false

parse:
  myst_enable_extensions: [dollarmath, amsmath, colon_fence, deflist]

bibtex_bibfiles:
  - book/references.bib

latex:
  # xelatex, not pdflatex: the chapters' markdown has Unicode (ξ, ρ, ¹, ², γ) that pdflatex rejects
  latex_engine: xelatex
  # Sphinx's own LaTeX layout: sphinx-jupyterbook-latex's class needs bbm.sty, which Debian
  # ships only in texlive-fonts-extra (a 500 MB download)
  use_jupyterbook_latex: false
  latex_documents:
    targetname: book.tex

sphinx:
  extra_extensions:
    - sphinx_exercise
  config:
    bibtex_reference_style: author_year
    nb_execution_show_tb: true
    suppress_warnings: ["mystnb.unknown_mime_type"]
    html_show_copyright: false
    html_context:
      default_mode: auto
    # the local copy that `make book` installs (.mathjax/), not a CDN; book/_static holds the
    # explorer's drawing code, served once and loaded on every page (it acts only where an explorer is)
    html_static_path: [.mathjax, book/_static]
    html_js_files: [explorer.js]
    html_css_files: [explorer.css, book.css]
    mathjax_path: mathjax/tex-mml-chtml.js
    # Every figure where its cell put it ([H], the float package Sphinx loads), not floating:
    # a float inside an exercise's solution (a framed box sphinx-exercise does not mark as one,
    # as Sphinx marks its admonitions) stops LaTeX with "Not in outer par mode"; and a figure
    # belongs beside the code that drew it.
    latex_elements:
      figure_align: H

# No repository address yet: when the book is published, add `repository: {url: ...}` here
# (README and book/run.md point readers to it) and turn the repository button on.
html:
  use_repository_button: false
  home_page_in_navbar: true
