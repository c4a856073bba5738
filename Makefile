# railnoise — set-up and everyday commands. Works on a fresh machine with python3 (>= 3.11).
PY ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
PORT ?= 5006
## ADDRESS=0.0.0.0 serves a class on the network: anyone who can reach this machine opens the
## dashboard (no authentication, no TLS; see "Serving a class" in README.md)
ADDRESS ?= 127.0.0.1
## server processes (make serve PROCS=2: a class on a 2-core machine; see the README)
PROCS ?= 1
## sessions built ahead while the server is idle (make serve POOL=30: a class arriving at once;
## ≈ 3.5 MB each; one process only, so not with PROCS; see the README)
POOL ?= 0

.PHONY: serve test test-fast install install-test browser-deps bench clean

$(BIN)/python:
	$(PY) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip

install: $(BIN)/python
	$(BIN)/pip install --quiet -e .

install-test: $(BIN)/python
	$(BIN)/pip install --quiet -e '.[test]'

## make serve: install everything and start the dashboard; prints the URL to open
## (http://localhost:$(PORT)/app). `railnoise serve` runs `panel serve railnoise_app/app.py` in
## its own place with 2 worker threads, allowing the websocket from localhost, 127.0.0.1 and
## $(ADDRESS):$(PORT) (any host name for 0.0.0.0)
serve: install
	@$(BIN)/railnoise serve --address $(ADDRESS) --port $(PORT) --threads 2 --procs $(PROCS) --pool $(POOL)

## Chromium for the browser tests comes from Debian (Playwright cannot download browsers here)
browser-deps:
	@command -v chromium >/dev/null 2>&1 || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; }

## make test: install the test dependencies and run the whole suite (slow and browser tests included)
test: install-test browser-deps
	$(BIN)/python -m pytest --nbmake tests notebooks

test-fast: install-test
	$(BIN)/python -m pytest -m "not slow and not browser"

bench: install-test
	for b in benchmarks/bench_*.py; do $(BIN)/python $$b || exit 1; done

clean:
	rm -rf $(VENV) .pytest_cache build *.egg-info
