# Two commands for a user: `make reproduce` and `make test`. Everything they need is set up here.
# A third, optional one: `make book` (the executed notebooks as a static HTML book, offline).
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
NOTEBOOKS := $(sort $(wildcard notebooks/[0-9]*.ipynb))
export MPLBACKEND := Agg
export PYTHONHASHSEED := 0

.PHONY: setup venv sysdeps firmware upload web reproduce book test test-fast bench strip student grade clean

setup: $(STAMP) sysdeps

# The Python side alone (no system packages, no sudo): what `make student` and `make grade` need.
venv: $(STAMP)

# Python side: a venv with the exact pins of environment.txt; a .pth file puts this checkout
# (thesis_lib) on the venv's path.
$(STAMP): environment.txt pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --disable-pip-version-check -r environment.txt
	$(PY) -c 'import pathlib, site; pathlib.Path(site.getsitepackages()[0], "thesis_lib.pth").write_text(str(pathlib.Path.cwd()) + "\n")'
	touch $(STAMP)

# Debian side: AVR toolchain, simavr, clang/libFuzzer, installed only when missing.
sysdeps:
	@bash tools/ensure_system_deps.sh

# The Arduino sketch (.elf/.hex, size budget) and the simavr harness of the emulated prototype.
firmware: sysdeps
	$(MAKE) -s -C firmware
	$(MAKE) -s -C firmware qfilter-lib
	$(MAKE) -s -C firmware/twin

# Flash the firmware onto a real UNO through its bootloader (avrdude): PORT=/dev/ttyACM0 names
# the port (a pty of the emulated UNO with optiboot too), without it the one attached ATmega328P
# board is found; VARIANT=nano-old for a Nano with the old 57600-baud bootloader
# (thesis_lib/devices/upload.py says what went wrong: no board, several, an UNO R4, dialout).
PORT ?=
VARIANT ?= uno
upload: setup
	$(MAKE) -s -C firmware
	$(PY) -m thesis_lib.devices.upload $(if $(PORT),--port "$(PORT)") --variant "$(VARIANT)"

# The prototype in the browser (web/): the pinned npm toolchain (npm ci from package-lock.json,
# no browser download), the scenarios from the library, the bundle web/dist/prototype.html (+ the
# anywidget module web/dist/widget.js) with the firmware HEX inlined.
WEB_STAMP := web/node_modules/.installed
$(WEB_STAMP): web/package.json web/package-lock.json
	cd web && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --loglevel=error
	touch $@
web: setup firmware $(WEB_STAMP)
	$(PY) web/tools/make_scenarios.py web/build/scenarios.json
	cd web && node build.mjs

# Execute every notebook (outputs go to build/notebooks; the committed ones stay clean),
# regenerate figures/ and write figures/INDEX.md; fails if any of fig1…fig38 is missing.
# THESIS_FULL_RUN=1: the long studies run at the thesis's full length (nbsetup.FULL_RUN);
# `make test` runs the short default a class sees.
# One cell may take this long (the full sea table of notebook 09 took ~13 min on a loaded machine).
# tools/run_notebooks.py executes through tools/nbexec.py: plain nbclient/nbconvert stalled on a
# missed zmq wake-up (the kernel's reply unread in the client's socket), see there.
# Notebook 09's two sea tables are its long cells: the rest table (10 runs of 600 s) took 5.3 min
# and the six-degree-of-freedom grid (76 runs of 40 s after 30 s) 3.3 min on an idle 2-core
# machine (the whole command 16.4 min from a fresh clone); the timeout leaves room for a slow one.
CELL_TIMEOUT ?= 2400
reproduce: setup firmware web
	mkdir -p figures build/notebooks
	THESIS_FULL_RUN=1 $(PY) tools/run_notebooks.py --out build/notebooks --cell-timeout $(CELL_TIMEOUT) $(NOTEBOOKS)
	@echo "figures written:"; ls figures
	$(PY) tools/figure_index.py --check

# The static HTML book of the executed notebooks (build/book/html/index.html; works offline:
# local MathJax, no CDN). Re-executes the notebooks only when build/notebooks is missing or
# older than them; builds web/ first (the prototype in the browser) when that target exists.
book: setup
	@if $(MAKE) -n web >/dev/null 2>&1; then $(MAKE) web; fi
	@stale=0; for nb in $(notdir $(NOTEBOOKS)); do \
	  [ build/notebooks/$$nb -nt notebooks/$$nb ] || stale=1; done; \
	  if [ $$stale = 1 ]; then $(MAKE) reproduce; fi
	$(PY) tools/build_book.py
	@echo "open build/book/html/index.html"

# Every test: unit tests, slow end-to-end runs, the notebooks under nbval-lax (short default),
# the student copies of build/student run top to bottom (tests/test_student_copies.py), and last
# the book built from the notebooks nbval just executed, opened in headless Chromium
# (tests/test_book.py).
test: setup firmware web student
	env -u THESIS_FULL_RUN $(PY) -m pytest --slow -q

# The fast subset only (what a plain `pytest` runs).
test-fast: setup
	$(PY) -m pytest -q

bench: setup firmware web
	$(PY) benchmarks/run.py

# Student copies: every notebook without its solution cells, in build/student/ (Python only).
student: venv
	$(PY) tools/make_student.py --out build/student

# Grade a class: SUBMISSIONS=DIR holds DIR/<student>/<notebook>.ipynb; writes DIR/grades.csv and
# DIR/feedback/<student>/<notebook>.ipynb (executed, with the feedback). Python only, offline.
# TIME_LIMIT=s: seconds per notebook (default 900; notebook 09 needs the most). JOBS=n: n
# submissions at once, each in its own kernel (default 1; more cores, more JOBS).
grade:
	@test -n "$(SUBMISSIONS)" || { echo "make grade: set SUBMISSIONS=DIR (DIR/<student>/<notebook>.ipynb)" >&2; exit 2; }
	@$(MAKE) -s venv
	env -u THESIS_FULL_RUN $(PY) tools/grade.py "$(SUBMISSIONS)" $(if $(TIME_LIMIT),--time-limit $(TIME_LIMIT)) $(if $(JOBS),--jobs $(JOBS))

# Remove outputs from the notebooks before committing.
strip: setup
	$(PY) -m jupyter nbconvert --clear-output --inplace $(NOTEBOOKS)

clean:
	rm -rf build figures
	-$(MAKE) -s -C firmware clean
	-$(MAKE) -s -C firmware/twin clean
	rm -rf web/dist web/build
