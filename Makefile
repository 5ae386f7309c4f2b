# Ombrage: `make demo` and `make test` set everything up themselves (see README.md).
VENV := .venv
LTS := .venv-lts
PY := $(VENV)/bin/python

.PHONY: demo test test-fast lint bench setup extension bytecode clean

setup: $(VENV)/.installed $(LTS)/.installed

$(VENV)/.installed: requirements/lock-py313.txt pyproject.toml tools/make-venv
	tools/make-venv $(VENV) 3.13 requirements/lock-py313.txt

$(LTS)/.installed: requirements/lock-py311-lts.txt pyproject.toml tools/make-venv
	tools/make-venv $(LTS) 3.11 requirements/lock-py311-lts.txt

demo: bytecode
	$(VENV)/bin/ombrage gallery --out out/demo

# The pipeline's bytecode: pip writes none for an editable install, and where PYTHONDONTWRITEBYTECODE
# is set no process writes it either, so each (the command, every Dask worker) would compile the
# sources again; compileall writes what is missing or stale (0.1 s when up to date).
bytecode: $(VENV)/.installed
	$(PY) -m compileall -q pipeline

# Everything runs twice: bpy 5.3 (Python 3.13, NumPy 2) and the bpy 4.5 LTS compatibility run
# (Python 3.11, NumPy 1.26, engine id BLENDER_EEVEE_NEXT), extension build and install included.
test: $(VENV)/.installed $(LTS)/.installed lint
	$(PY) -m pytest -q
	$(LTS)/bin/python -m pytest -q -p no:cacheprovider

# ruff's rules and exceptions are in pyproject.toml ([tool.ruff]).
lint: $(VENV)/.installed
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

test-fast: $(VENV)/.installed
	$(PY) -m pytest -q -m "not bpy"

# Per-platform extension zips in dist/, built by Blender's own blender_ext.py (wheels fetched into wheels/).
extension: $(VENV)/.installed
	$(PY) tools/make_extension.py

bench: bytecode
	$(PY) benchmarks/raster.py
	$(PY) benchmarks/uv.py
	$(PY) benchmarks/texture.py
	$(PY) benchmarks/raytrace.py
	$(PY) benchmarks/dense.py
	$(PY) benchmarks/radiosity.py
	$(PY) benchmarks/ui.py
	$(PY) benchmarks/gallery.py

clean:
	rm -rf out dist wheels $(VENV) $(LTS)
