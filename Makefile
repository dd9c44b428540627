# slitflow: two commands on a fresh Debian 12 machine.
#   make demo   installs what is missing, then prepares the demo study and checks every deck
#   make test   installs what is missing, then runs ruff and the test suite
# Root installs Debian packages directly; other users need sudo.

VENV    ?= .venv
PYTHON  ?= python3
SUDO    := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
APT     := DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -q --no-install-recommends
# Debian packages the tests use: LIGGGHTS itself, MPI for --np, stdbuf (coreutils).
DEB_PKGS := liggghts openmpi-bin

.PHONY: demo test deps debs venv clean

deps: debs venv

debs:
	@missing=""; for p in $(DEB_PKGS); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  $(SUDO) apt-get update -q && $(APT) $$missing; \
	fi

venv: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml
	@$(PYTHON) -m venv $(VENV) 2>/dev/null || { $(SUDO) apt-get update -q && $(APT) python3-venv python3-pip && $(PYTHON) -m venv $(VENV); }
	$(VENV)/bin/pip install -q --upgrade pip
	$(VENV)/bin/pip install -q -e '.[dev]'
	@touch $@

demo: deps
	$(VENV)/bin/slitflow prepare --preset demo --out runs/demo --check

test: deps
	$(VENV)/bin/ruff check .
	$(VENV)/bin/pytest -q -ra

clean:
	rm -rf $(VENV) runs
