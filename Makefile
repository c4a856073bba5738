# railnoise — set-up and everyday commands. Works on a fresh machine with python3 (>= 3.11).
PY ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
PORT ?= 5006

.PHONY: serve test test-fast install install-test browser-deps bench clean

$(BIN)/python:
	$(PY) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip

install: $(BIN)/python
	$(BIN)/pip install --quiet -e .

install-test: $(BIN)/python
	$(BIN)/pip install --quiet -e '.[test]'

## make serve: install everything and start the dashboard on http://localhost:$(PORT)
serve: install
	$(BIN)/panel serve railnoise_app/app.py --setup railnoise_app/serve_setup.py --warm --num-threads 2 --port $(PORT) --address 127.0.0.1 --allow-websocket-origin=localhost:$(PORT) --allow-websocket-origin=127.0.0.1:$(PORT)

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
