# The two commands README.md leads with. Each installs what it needs on a fresh machine.
VENV ?= .venv

.PHONY: render test setup clean references api-docs examples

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

api-docs: setup  # the API reference from the docstrings (pdoc) into out/api/index.html
	$(VENV)/bin/pip install -q 'pdoc>=14,<17'
	$(VENV)/bin/python scripts/api_docs.py out/api

examples: setup  # regenerate examples/hill.png and examples/crate.glb
	$(VENV)/bin/python examples/make_assets.py
