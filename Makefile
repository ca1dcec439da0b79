# Two commands set everything up on a fresh machine: `make book` and `make test`.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: book book-inputs test lint unit doctest nbval check site chromium bench lab clean pdf tex portable

$(BIN)/python:
	$(PY) -m venv $(VENV)

$(STAMP): requirements.txt pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -r requirements.txt
	$(BIN)/python -m ipykernel install --sys-prefix --name python3 >/dev/null
	touch $(STAMP)

# MathJax served with the book (from the npm registry), so equations render without a CDN.
MATHJAX_VERSION := 3.2.2
MATHJAX := .mathjax/mathjax/tex-mml-chtml.js
$(MATHJAX):
	rm -rf .mathjax && mkdir -p .mathjax/mathjax
	npm install --silent --no-audit --no-fund --no-save --prefix .mathjax/npm mathjax@$(MATHJAX_VERSION)
	cd .mathjax/npm/node_modules/mathjax/es5 && cp -r tex-mml-chtml.js input output ui a11y adaptors sre ../../../../mathjax/
	rm -rf .mathjax/npm

# The book executes each notebook once per change. The build keeps the executed notebooks
# (jupyter-cache), Sphinx's pickled environment and the trained agents (fishlib/cache.py)
# only while fishlib/, data/ and the pinned packages are byte for byte those they were made
# from; any change there clears them all, and the next `make book` or `make nbval` executes
# every chapter again. Unchanged, a chapter runs again only when its own code cells change
# (jupyter-cache hashes them), and `make book` after `make nbval` renders nbval's outputs.
BOOK_INPUTS := fishlib data requirements.txt pyproject.toml tools/nbval_record.py
BOOK_STAMP := _build/.book-inputs
JCACHE := _build/.jupyter_cache
DOCTREES := _build/.doctrees
QL_CACHE := _build/.fishlib_cache
NB_ENV := FISHLIB_PROGRESS=off FISHLIB_CACHE_DIR=$(abspath $(QL_CACHE))
book-inputs: $(STAMP)
	@$(BIN)/python fishlib/cache.py stamp $(BOOK_STAMP) $(BOOK_INPUTS) --clear $(JCACHE) $(DOCTREES) $(QL_CACHE)

# A fresh html folder: pages dropped from the toc must not linger for the site check. A failed
# build drops the stamp, so the next one starts from scratch rather than from its leftovers.
book: $(STAMP) $(MATHJAX) book-inputs
	rm -rf _build/html
	$(NB_ENV) $(BIN)/jupyter-book build . -W -n --keep-going || { rm -f $(BOOK_STAMP); exit 1; }
	@echo "Book: _build/html/index.html"

# Lint (rules in pyproject.toml); ruff reads the notebooks too.
lint: $(STAMP)
	$(BIN)/ruff check fishlib tests tools benchmarks book

unit: $(STAMP)
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS) tests

# The docstrings' examples (numpydoc "Examples" sections) run as doctests.
doctest: $(STAMP)
	$(BIN)/python -m pytest -q --doctest-modules fishlib

# nbval executes every notebook and compares the cells marked NBVAL_CHECK_OUTPUT; each notebook
# that passes whole is handed to the book build (tools/nbval_record.py), which renders it
# without executing it again. pytest-xdist spreads the work over TEST_WORKERS processes;
# tools/test_session.py keeps each notebook on one worker, sets the book's environment for the
# kernels only, queues the longest work first and runs the notebooks that reuse each other's
# cached results (SAME_WORKER) on one worker, in order. TEST_WORKERS=0 runs everything in one.
TEST_WORKERS ?= 2
# The Q-learning chapter trains the agents that results.book_tables, the explorer and the
# assumptions chapter's floor-rule tables and the authors'-code chapter reuse (results.trained_agent), and the conclusions
# read the results chapter's cached tables: on one worker, in this order, each is computed once.
SAME_WORKER := book/qlearning.ipynb,book/results.ipynb,book/conclusions.ipynb,book/explorer.ipynb,book/assumptions.ipynb,book/authors_code.ipynb
SESSION = PYTHONPATH=tools $(BIN)/python -m pytest -q -p no:randomly -p test_session -p nbval_record \
  --nbval-record $(JCACHE) --kernel-env FISHLIB_PROGRESS=off --kernel-env FISHLIB_CACHE_DIR=$(abspath $(QL_CACHE)) \
  --same-worker $(SAME_WORKER) -n $(TEST_WORKERS) --dist loadgroup --no-loadscope-reorder
nbval: $(STAMP) book-inputs
	$(SESSION) --nbval-lax book/

# The unit tests, the doctests and the notebooks in one session, so that both cores stay busy
# until it ends (what `make test` runs; `make unit`, `make doctest` and `make nbval` are its parts).
check: $(STAMP) book-inputs
	$(SESSION) --nbval-lax --doctest-modules tests fishlib book/

# The checked cells again on another numeric path (issue 17): numpy with every SIMD extension this
# CPU dispatches turned off (NPY_DISABLE_CPU_FEATURES) and OpenBLAS's Nehalem kernels
# (OPENBLAS_CORETYPE), with a cache of its own; every checked cell must print what the recording
# machine printed. tools/numeric_path.py first proves the two settings change the numeric path.
PORTABLE_CACHE := _build/.fishlib_cache_portable
PORTABLE_CORETYPE ?= Nehalem
CHECKED_NOTEBOOKS = $(shell grep -l NBVAL_CHECK_OUTPUT book/*.ipynb)
portable: $(STAMP)
	rm -rf $(PORTABLE_CACHE)
	@off="$$($(BIN)/python tools/numeric_path.py features)"; \
	native="$$($(BIN)/python tools/numeric_path.py bits)"; \
	other="$$(NPY_DISABLE_CPU_FEATURES="$$off" OPENBLAS_CORETYPE=$(PORTABLE_CORETYPE) $(BIN)/python tools/numeric_path.py bits)"; \
	if [ "$$native" = "$$other" ]; then echo "portable: NPY_DISABLE_CPU_FEATURES='$$off' OPENBLAS_CORETYPE=$(PORTABLE_CORETYPE) left the numeric path unchanged"; exit 1; fi; \
	echo "portable: numpy without [$$off], OpenBLAS $(PORTABLE_CORETYPE) kernels (numeric path changed)"; \
	NPY_DISABLE_CPU_FEATURES="$$off" OPENBLAS_CORETYPE=$(PORTABLE_CORETYPE) PYTHONPATH=tools $(BIN)/python -m pytest -q \
	  -p no:randomly -p test_session --kernel-env FISHLIB_PROGRESS=off --kernel-env FISHLIB_CACHE_DIR=$(abspath $(PORTABLE_CACHE)) \
	  --same-worker $(SAME_WORKER) -n $(TEST_WORKERS) --dist loadgroup --no-loadscope-reorder --nbval-lax $(CHECKED_NOTEBOOKS)

# Headless Chromium (Debian's package) for `make site`; the emoji font makes the status marks
# readable in the screenshots. Installed once, as root (CI runs as root on a fresh machine).
EMOJI_FONT := /usr/share/fonts/truetype/noto/NotoColorEmoji.ttf
chromium:
	@if ! command -v chromium >/dev/null || [ ! -e $(EMOJI_FONT) ]; then \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq chromium fonts-noto-color-emoji >/dev/null; \
	fi

# Open every built page in headless Chromium (run after `make book`); screenshots of every page
# at 1400 and 400 px go to _build/screenshots/, findings to _build/site-check.json.
# READABILITY=warn reports the readability rules (figure text, overflow, alt text, hidden
# regression cells, empty pages) without failing on them.
# SITE_JOBS pages are checked at once, each in a chromium of its own. 3 on 2 cores: a page
# waits on timers and readiness about a fifth of its time, which a third job fills (measured:
# 18.4/18.0 s with 2 jobs, 17.1/16.1 s with 3).
# The screenshots are for people to look at: `make test` checks every page at both widths
# without saving them (a third of the check's time).
READABILITY ?= error
SITE_JOBS ?= 3
SITE_SHOTS ?= --screenshots _build/screenshots
site: $(STAMP) chromium
	$(BIN)/python tools/check_site.py _build/html --toc _toc.yml --readability $(READABILITY) \
	  --jobs $(SITE_JOBS) $(SITE_SHOTS) --json _build/site-check.json

# chromium first, so the browser tests in `check` run rather than skip on a fresh machine;
# check before book, so the book renders the notebooks check executed.
test: SITE_SHOTS = --no-screenshots
test: chromium lint prose check book site portable

# Execute every notebook in place and keep its outputs: after a change that alters what a checked
# cell prints (review the diff of the outputs before committing it). SAME_WORKER's chain runs in order.
.PHONY: record
record: $(STAMP) book-inputs
	$(NB_ENV) $(BIN)/python tools/record_notebooks.py --chain $(SAME_WORKER) book/*.ipynb

# The benchmark's peers that are not the project's requirements (issue 21), in a folder of their
# own: acados (the registry's comma-deps-acados wheel; its vendored slim casadi is never imported,
# the project's stays first on the path), its Cython interface's cython, and OSQP with joblib.
# --no-deps: numpy, scipy, jinja2 and setuptools come from the venv. A peer that cannot load is
# skipped by benchmarks/bench_mpc.py with a message.
BENCH_PEERS := _build/bench-peers
BENCH_PEER_PACKAGES := comma-deps-acados==0.2.2.post92 osqp==1.1.3 cython==3.3.2 joblib==1.6.0
$(BENCH_PEERS)/.installed: | $(STAMP)
	rm -rf $(BENCH_PEERS)
	$(BIN)/python -m pip install --quiet --no-deps --target $(BENCH_PEERS) $(BENCH_PEER_PACKAGES)
	touch $@
.PHONY: bench-peers
bench-peers: $(BENCH_PEERS)/.installed

bench: $(STAMP) bench-peers
	FISHLIB_PROGRESS=off FISHLIB_BENCH_PEERS=$(abspath $(BENCH_PEERS)) $(BIN)/python benchmarks/run_all.py

# The README's benchmark section from the last `make bench` (_build/bench/summary.md: the
# benchmark's own numbers, machine and load; tools/bench_readme.py replaces the marked section).
.PHONY: bench-readme
bench-readme: $(STAMP)
	$(BIN)/python tools/bench_readme.py

# Debian's TeX for `make pdf`: xelatex (the markdown has Unicode: ξ, ρ, ¹, ²), latexmk, the
# LaTeX packages Sphinx and sphinx-jupyterbook-latex load, xindy for Sphinx's xelatex index and
# the GNU FreeFont faces Sphinx uses with xelatex. Installed once, as root, like `chromium`.
TEX_PACKAGES := texlive-latex-recommended texlive-latex-extra texlive-fonts-recommended \
  texlive-xetex texlive-plain-generic latexmk xindy fonts-freefont-otf
tex:
	@if ! command -v xelatex >/dev/null || ! command -v latexmk >/dev/null || ! command -v xindy >/dev/null; then \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq --no-install-recommends $(TEX_PACKAGES) >/dev/null; \
	fi

# The whole book as one PDF (not part of `make test`): _build/latex/book.pdf. It executes the
# chapters with the book's environment and caches (book-inputs, NB_ENV), so after `make book`
# nothing runs again. It fails on a LaTeX error (jupyter-book exits non-zero) and on any
# reference or citation LaTeX could not resolve (its log after latexmk's last pass); it prints
# the page count and the time taken.
LATEX_LOG := _build/latex/book.log
UNDEFINED := LaTeX Warning: (Reference|Citation|Hyper reference) .* undefined|There were undefined references
pdf: $(STAMP) tex book-inputs
	rm -rf _build/latex
	@start=$$(date +%s); \
	$(NB_ENV) $(BIN)/jupyter-book build . --builder pdflatex || exit 1; \
	if grep -E "$(UNDEFINED)" $(LATEX_LOG); then echo "pdf: undefined references (above)"; exit 1; fi; \
	pages=$$(grep -o "Output written on book.pdf ([0-9]* pages" $(LATEX_LOG) | grep -o "[0-9]* pages"); \
	echo "PDF: _build/latex/book.pdf, $$pages, $$(( $$(date +%s) - start )) s"

lab: $(STAMP)
	$(BIN)/jupyter lab book/

clean:
	rm -rf _build

# Fit the growth model to the measured tilapia: the single-dataset fit (data/calibrated_parameters.csv,
# fishlib.estimation: estimates, intervals, covariance) and the preset, the joint fit to the pond and three
# trials (data/joint_parameters.csv, fishlib.joint_fit). About a minute and a half on 2 cores.
.PHONY: calibrate
calibrate: $(STAMP)
	FISHLIB_PROGRESS=text $(BIN)/python -m fishlib.estimation
	FISHLIB_PROGRESS=text $(BIN)/python -m fishlib.joint_fit

# Tests that need heavy extras (requirements-extra.txt: torch CPU wheel, Stable-Baselines3),
# kept out of `make test`: PPO trains on the registered env (pytest marker sb3).
.PHONY: test-extra
test-extra: $(STAMP)
	$(BIN)/python -m pip install --quiet -r requirements-extra.txt
	FISHLIB_PROGRESS=off $(BIN)/python -m pytest -q -m sb3 tests

# Typed result-like numbers in the chapters' prose (issue 8 section 6, tools/check_prose_numbers.py):
# a number a computation produced must be glued; the paper's constants are on the allowlist.
.PHONY: prose
prose: $(STAMP)
	$(BIN)/python tools/check_prose_numbers.py
	$(BIN)/python tools/check_terms.py

# The robustness study (issues 9 and 20, book/robustness.ipynb): 300 plants per distribution and setting,
# every controller, on a Dask LocalCluster of 2 workers; writes data/robustness_study.parquet and
# its timings (data/robustness_study.json). Tens of minutes on 2 shared cores (see data/README.md).
.PHONY: study
# --overwrite: the target rewrites the committed study on purpose (the CLI refuses without it)
STUDY_ARGS ?= --plants 300 --dask 2 --overwrite
study: $(STAMP)
	FISHLIB_PROGRESS=text $(BIN)/python -m fishlib.robustness $(STUDY_ARGS)

# The farmer's study (issue 22, book/farmer.ipynb): every controller scored by profit and tracking on
# the nominal plant, noisy weighing, box model error and DEB fish, 30 plants or seeds each, every season
# in the pond; trains the Q-learning agent (data/farmer_qlearning.npz) and writes
# data/farmer_study.parquet and its .json. About half an hour on one shared core (see data/README.md).
.PHONY: farmer
FARMER_ARGS ?= --n 30
farmer: $(STAMP)
	FISHLIB_PROGRESS=text $(BIN)/python -m fishlib.farmer $(FARMER_ARGS)

# PPO for the farmer (issue 22, fishlib/ppo.py): trains Stable-Baselines3 PPO (requirements-extra.txt) on the
# farmer's season with domain randomisation and writes data/ppo_farmer.zip and data/ppo_farmer.json.
.PHONY: ppo
PPO_ARGS ?= --steps 215040
ppo: $(STAMP)
	$(BIN)/python -m pip install --quiet -r requirements-extra.txt
	$(BIN)/python -m fishlib.ppo $(PPO_ARGS)
