# Two commands set everything up on a fresh machine: `make book` and `make test`.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: book test unit nbval site chromium bench lab clean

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

# A fresh html folder: pages dropped from the toc must not linger for the site check.
book: $(STAMP) $(MATHJAX)
	rm -rf _build/html
	FISHLIB_PROGRESS=off $(BIN)/jupyter-book build . -W -n --keep-going
	@echo "Book: _build/html/index.html"

unit: $(STAMP)
	$(BIN)/python -m pytest -q tests

nbval: $(STAMP)
	FISHLIB_PROGRESS=off $(BIN)/python -m pytest -q --nbval-lax -p no:randomly book/

# Headless Chromium (Debian's package) for `make site`; the emoji font makes the status marks
# readable in the screenshots. Installed once, as root (CI runs as root on a fresh machine).
EMOJI_FONT := /usr/share/fonts/truetype/noto/NotoColorEmoji.ttf
chromium:
	@if ! command -v chromium >/dev/null || [ ! -e $(EMOJI_FONT) ]; then \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq chromium fonts-noto-color-emoji >/dev/null; \
	fi

# Open every built page in headless Chromium (run after `make book`); screenshots go to
# _build/screenshots/, findings to _build/site-check.json.
site: $(STAMP) chromium
	$(BIN)/python tools/check_site.py _build/html --toc _toc.yml \
	  --screenshots _build/screenshots --json _build/site-check.json

# chromium first, so the browser test in `unit` runs rather than skips on a fresh machine.
test: chromium unit prose nbval book site

bench: $(STAMP)
	$(BIN)/python benchmarks/run_all.py

lab: $(STAMP)
	$(BIN)/jupyter lab book/

clean:
	rm -rf _build

# Fit the growth model to the measured tilapia and write data/calibrated_parameters.csv
# (estimates, intervals, covariance; fishlib.estimation). About a minute on 2 cores.
.PHONY: calibrate
calibrate: $(STAMP)
	FISHLIB_PROGRESS=text $(BIN)/python -m fishlib.estimation

# Typed result-like numbers in the chapters' prose (issue 8 section 6, tools/check_prose_numbers.py).
# Report-only until the chapters are glued: drop --report to make it fail the build.
.PHONY: prose
prose: $(STAMP)
	$(BIN)/python tools/check_prose_numbers.py --report
