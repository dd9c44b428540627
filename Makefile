# slitflow: two commands on a fresh Debian 12 machine.
#   make demo   installs what is missing, then prepares, runs and reports the demo study
#   make test   installs what is missing, then runs ruff and the test suite
#   make docs   rewrites the write-ups (docs/reproduction.md, docs/design.md) from the archives
# Root installs Debian packages directly; other users need sudo.

VENV    ?= .venv
PYTHON  ?= python3
SUDO    := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
APT     := DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -q --no-install-recommends
# Debian packages slitflow uses: LIGGGHTS itself, MPI for --np, and ParaView's pvpython with a
# virtual X server for `slitflow paraview CASE --screenshot` (Debian's ParaView renders only
# with an X server).
DEB_PKGS := liggghts openmpi-bin python3-paraview xvfb xauth
# and those only the tests use: a single-node Slurm cluster for the cluster backend's
# integration test, and Chromium, the headless browser tests/test_report_browser.py opens
# report.html in.
TEST_DEB_PKGS := slurm-wlm munge chromium

.PHONY: demo test docs reports deps debs test-debs install-debs venv clean

deps: debs venv

debs:
	@$(MAKE) --no-print-directory install-debs PKGS="$(DEB_PKGS)"

test-debs:
	@$(MAKE) --no-print-directory install-debs PKGS="$(TEST_DEB_PKGS)"

install-debs:
	@missing=""; for p in $(PKGS); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  $(SUDO) apt-get update -qq && $(APT) $$missing; \
	fi

venv: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml setup.py slitflow/io/dump/_numkernel.c
	@$(PYTHON) -m venv $(VENV) 2>/dev/null || { $(SUDO) apt-get update -q && $(APT) python3-venv python3-pip && $(PYTHON) -m venv $(VENV); }
	$(VENV)/bin/pip install -qq --upgrade pip
	$(VENV)/bin/pip install -qq -e '.[dev]'
	@touch $@

demo: deps
	$(VENV)/bin/slitflow prepare --preset demo --out runs/demo
	$(VENV)/bin/slitflow run runs/demo
	$(VENV)/bin/slitflow report runs/demo
	@echo "demo report: runs/demo/report.md (ParaView: runs/demo/<case>/paraview/case.pvd)"

# docs/reproduction.md and docs/design.md rendered from docs/writeup/ and the archives
docs: venv
	$(VENV)/bin/python -m slitflow.writeup

# every committed report folder under docs/reproduction remade with its own command, then the
# write-ups from them (minutes: the reports draw their figures and pictures)
reports: venv
	$(VENV)/bin/python -m slitflow.writeup --reports

# The suite in two passes: everything not marked `serial` on TEST_WORKERS xdist workers (a file
# per worker at a time, so each builds its own session fixtures and a file's module fixtures
# once), then the `serial` tests alone (MPI, Slurm). Both passes run; either failing fails.
TEST_WORKERS ?= auto

test: deps test-debs
	$(VENV)/bin/ruff check .
	status=0; \
	$(VENV)/bin/pytest -q -ra -n $(TEST_WORKERS) --dist loadfile -m "not serial" || status=$$?; \
	$(VENV)/bin/pytest -q -ra -m serial || status=$$?; \
	exit $$status

clean:
	rm -rf $(VENV) runs
