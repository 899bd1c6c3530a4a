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
