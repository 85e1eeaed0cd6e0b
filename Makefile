# The two commands README.md leads with. Each installs what it needs on a fresh machine.
VENV ?= .venv

.PHONY: render test setup clean references

render: setup
	$(VENV)/bin/atoll render --out out/island.png

test: setup
	$(VENV)/bin/python -m pytest -q

setup:
	@VENV=$(VENV) scripts/setup.sh

clean:
	rm -rf $(VENV) out .pytest_cache

references: setup  # regenerate tests/reference/*.png after an intended change of the image
	cd tests && ../$(VENV)/bin/python reference_views.py
