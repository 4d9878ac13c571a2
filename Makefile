# dexrobust: every target runs in .venv, built from environment.txt when missing or older.
PY      := .venv/bin/python
STAMP   := .venv/.stamp-env
NB      := $(sort $(wildcard notebooks/*.ipynb))
export MUJOCO_GL ?= egl
# The library writes only where it is told (dexlib.paths.output): the pipeline writes into
# this checkout's figures/, make test into a fresh temporary folder.
export DEXROBUST_DATA := $(CURDIR)/figures
ENSEMBLE := figures/data/ensemble_2d.csv
ENSEMBLE_3D := figures/data/ensemble_3d.csv

# make smoke: in under a minute, that the install works (dexlib.tools.smoke)
.PHONY: smoke env peer-env test figures pipeline check-outputs notebooks bench clean keyframes redesign atlas ensemble

env: $(STAMP)

$(STAMP): environment.txt pyproject.toml
	test -x $(PY) || python3 -m venv .venv
	$(PY) -m pip install --quiet --upgrade pip==26.3
	$(PY) -m pip install --quiet --only-binary=:all: -r environment.txt
	$(PY) -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $(STAMP)

test: $(STAMP)
	$(PY) -m ruff check dexlib tests
	.venv/bin/lint-imports
	d=$$(mktemp -d) && trap 'rm -rf "$$d"' EXIT && export DEXROBUST_DATA=$$d && \
	$(PY) -m pytest -q tests && \
	$(PY) -m pytest -q --doctest-modules dexlib/robust && \
	$(PY) -m pytest -q --nbval-lax --nbval-current-env -p no:cacheprovider notebooks

SRC     := $(shell find dexlib -name "*.py")
# Execute a notebook, drop its progress-bar widgets (random ids, wall times), so that a rerun
# without a change in its inputs leaves it byte-identical, and write it back atomically (a
# killed run leaves the notebook as it was).
run_nb   = $(PY) -m dexlib.tools.nbclean --execute $(1)
DONE     = figures/data/.done-
CODE_FIGS := figures/fig01_framework.png figures/fig02_generalized_plant.png \
             figures/fig03_closed_loop_lft.png figures/fig04_hands.png

# Execute every notebook in place (outputs stored, as committed), in order.
notebooks: $(STAMP)
	for nb in $(NB); do DEXROBUST_FULL=1 $(PY) -m dexlib.tools.nbclean --execute $$nb || exit 1; done

# The main job: the whole pipeline, which writes models/controllers/ and figures/ and then
# REPRODUCTION.md.  Each step reruns only when it, the library, or what it reads has changed;
# a second `make figures` runs only the output check.
# First the damage check (dexlib.tools.outputs): an output that is empty or does not parse is
# deleted and its notebook's stamp removed, a truncated notebook restored from git, so that the
# time stamps below never take a damaged file for a finished one.
figures: check-outputs
	$(MAKE) --no-print-directory pipeline

check-outputs: $(STAMP)
	$(PY) -m dexlib.tools.outputs

pipeline: $(DONE)01 $(DONE)02 $(DONE)03 $(DONE)04 $(DONE)05 $(DONE)06 $(CODE_FIGS) $(ENSEMBLE) $(ENSEMBLE_3D) REPRODUCTION.md

# Figs. 1-3 (block diagrams) and 4 (renders of the hands): drawn from code and models alone.
$(CODE_FIGS) &: $(wildcard dexlib/figures/*.py) models/planar_hand.xml models/hand3d.xml | $(STAMP)
	$(PY) -m dexlib.figures

# The design ensembles (dexlib.experiments.ensemble): 13 planar D-K designs (PLANAR) and 6 3D ones
# (THREE_D), regenerated from the settings the paper leaves open and from rounding, each certified
# and run in MuJoCo (about 5 minutes each on 2 cores); the report's ensemble rows read their tables.
ENSEMBLE_ARGS := --designs models/controllers/ensemble_2d --data figures/data
ENSEMBLE_3D_ARGS := --hand 3d --designs models/controllers/ensemble_3d --data figures/data
$(ENSEMBLE) figures/data/ensemble_2d_psi.csv figures/data/ensemble_2d_nominal.csv &: models/controllers/plant_2d.npz $(SRC) | $(STAMP)
	$(PY) -m dexlib.experiments.ensemble $(ENSEMBLE_ARGS)

$(ENSEMBLE_3D): models/controllers/plant_3d.npz $(SRC) | $(STAMP)
	$(PY) -m dexlib.experiments.ensemble $(ENSEMBLE_3D_ARGS)

ensemble: $(STAMP)
	$(PY) -m dexlib.experiments.ensemble $(ENSEMBLE_ARGS)
	$(PY) -m dexlib.experiments.ensemble $(ENSEMBLE_3D_ARGS)

REPRODUCTION.md: $(wildcard dexlib/report/*.py) $(DONE)01 $(DONE)03 $(DONE)04 $(DONE)05 $(CODE_FIGS) $(ENSEMBLE) $(ENSEMBLE_3D)
	$(PY) -m dexlib.report.reproduction --report REPRODUCTION.md --readme README.md

$(DONE)01: notebooks/01_lft_model.ipynb models/planar_hand.xml models/hand3d.xml $(SRC) | $(STAMP)
	$(call run_nb,$<)
	@mkdir -p figures/data && touch $@

$(DONE)02: notebooks/02_weighting_functions.ipynb $(DONE)01 $(SRC) | $(STAMP)
	$(call run_nb,$<)
	@touch $@

# Notebook 03 computes its tables of the saved controllers and the fresh 3D design here
# (DEXROBUST_FULL=1); under nbval it reads the tables from figures/data/.
$(DONE)03: notebooks/03_dk_iteration.ipynb $(DONE)01 $(SRC) | $(STAMP)
	DEXROBUST_FULL=1 $(call run_nb,$<)
	@touch $@

# Notebook 04 simulates its run sets in full here (DEXROBUST_FULL=1, two processes); under
# nbval (make test) it reads them from figures/data/*.csv and re-runs a few runs of them.
$(DONE)04: notebooks/04_planar_manipulation.ipynb $(DONE)03 $(SRC) | $(STAMP)
	DEXROBUST_FULL=1 $(call run_nb,$<)
	@touch $@

$(DONE)05: notebooks/05_3d_manipulation.ipynb $(DONE)03 $(SRC) | $(STAMP)
	$(call run_nb,$<)
	@touch $@

# Notebook 06 draws the robustness atlas from the stored sweep (figures/data/atlas/*.parquet);
# `make atlas` runs the sweep first (it resumes: only runs not stored are simulated).
ATLAS_DATA := $(wildcard figures/data/atlas/*.parquet)
$(DONE)06: notebooks/06_robustness_atlas.ipynb $(DONE)03 $(ATLAS_DATA) $(SRC) | $(STAMP)
	$(call run_nb,$<)
	@touch $@

# The robustness atlas (beyond the paper): on a local process pool, or on a Dask cluster with
# `make atlas SCHEDULER=tcp://host:8786`.
SCHEDULER ?=
atlas: $(STAMP)
	$(PY) -m dexlib.experiments.atlas --store figures/data/atlas $(if $(SCHEDULER),--scheduler $(SCHEDULER))
	$(call run_nb,notebooks/06_robustness_atlas.ipynb)
	@mkdir -p figures/data && touch $(DONE)06

# Redesign the controllers (K_2d, K_2d_dksyn, K_3d, K_2d_nofl) on this machine and rerun
# everything after them.  D-K on this plant depends on floating-point rounding, so the
# controllers can differ from the committed ones; without this target the notebooks keep them.
redesign: $(STAMP)
	rm -f $(DONE)03 $(DONE)04 $(DONE)05
	DEXROBUST_REDESIGN=1 $(MAKE) --no-print-directory figures

smoke: $(STAMP)
	$(PY) -m dexlib.tools.smoke

bench: $(STAMP)
	$(PY) -m dexlib.tools.bench --page BENCHMARKS.md

# dkpy 0.1.9 in a venv of its own, for the peer rows of make bench (never in environment.txt)
peer-env: .venv-dkpy/.stamp-env

.venv-dkpy/.stamp-env: environment-dkpy.txt
	test -x .venv-dkpy/bin/python || python3 -m venv .venv-dkpy
	.venv-dkpy/bin/python -m pip install --quiet --only-binary=:all: -r environment-dkpy.txt
	touch $@

keyframes: $(STAMP)
	$(PY) -m dexlib.tools.keyframes

clean:
	rm -rf .venv .pytest_cache
	find . -name __pycache__ -type d -prune -exec rm -rf {} +
