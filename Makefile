# dexrobust: every target runs in .venv, built from environment.txt when missing or older.
PY      := .venv/bin/python
STAMP   := .venv/.stamp-env
NB      := $(sort $(wildcard notebooks/*.ipynb))
export MUJOCO_GL ?= egl

.PHONY: env test figures notebooks bench clean keyframes

env: $(STAMP)

$(STAMP): environment.txt pyproject.toml
	test -x $(PY) || python3 -m venv .venv
	$(PY) -m pip install --quiet --upgrade pip==26.3
	$(PY) -m pip install --quiet --only-binary=:all: -r environment.txt
	$(PY) -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $(STAMP)

test: $(STAMP)
	$(PY) -m pytest -q tests
	$(PY) -m pytest -q --nbval-lax --nbval-current-env -p no:cacheprovider notebooks

# Execute every notebook in place (outputs stored, as committed), in order.
notebooks: $(STAMP)
	for nb in $(NB); do \
	  $(PY) -m jupyter nbconvert --to notebook --execute --inplace \
	    --ExecutePreprocessor.timeout=1200 $$nb || exit 1; done

# The main job: the whole pipeline, which writes models/controllers/ and figures/.
figures: notebooks

bench: $(STAMP)
	$(PY) -m dexlib.bench

keyframes: $(STAMP)
	$(PY) -m dexlib.keyframes

clean:
	rm -rf .venv .pytest_cache
	find . -name __pycache__ -type d -prune -exec rm -rf {} +
