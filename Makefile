# The two commands README.md leads with. Each installs what it needs on a fresh machine.
VENV ?= .venv

.PHONY: render test setup clean

render: setup
	$(VENV)/bin/atoll render --out out/island.png

test: setup
	$(VENV)/bin/python -m pytest -q

setup:
	@VENV=$(VENV) scripts/setup.sh

clean:
	rm -rf $(VENV) out .pytest_cache
