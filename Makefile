# Two commands for a fresh machine:  make demo   and   make test
# Each builds the virtual environments it needs under .venvs/ (CPython 3.11, which bpy requires).

PYTHON ?= python3.11
BLENDERS := 4.2 4.5 5.0
DEV := .venvs/dev/bin/python

.PHONY: test lint test-core demo bench extension clean
# keep the venv stamps: make would otherwise delete them as intermediate files
.PRECIOUS: .venvs/%/.ready

test: lint test-core $(addprefix test-blender-,$(BLENDERS))

.venvs/%/.ready: requirements/%.txt
	rm -rf .venvs/$*
	$(PYTHON) -m venv .venvs/$*
	.venvs/$*/bin/python -m pip install --quiet --upgrade pip
	.venvs/$*/bin/python -m pip install --quiet -r $<
	touch $@

# the dev venv also holds this checkout as the package ``mocapseg`` (editable), the one way tests and benches import it
.venvs/dev/.ready: requirements/dev.txt pyproject.toml
	rm -rf .venvs/dev
	$(PYTHON) -m venv .venvs/dev
	.venvs/dev/bin/python -m pip install --quiet --upgrade pip
	.venvs/dev/bin/python -m pip install --quiet -r requirements/dev.txt
	.venvs/dev/bin/python -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $@

lint: .venvs/dev/.ready
	.venvs/dev/bin/ruff check .

test-core: .venvs/dev/.ready
	$(DEV) -m pytest tests/core tests/batch

test-blender-%: .venvs/bpy-%/.ready
	.venvs/bpy-$*/bin/python -m pytest tests/blender

demo: .venvs/dev/.ready
	$(DEV) tools/demo.py

bench: .venvs/dev/.ready
	$(DEV) bench/run.py

extension: .venvs/dev/.ready
	$(DEV) tools/build_extension.py

clean:
	rm -rf .venvs dist out wheels
