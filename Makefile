# gsl-campaigns: `make campaign` installs what is missing and runs the default campaign;
# `make test` is the fast test tier, `make test-all` the whole suite (.ci/run).
SHELL := /bin/bash
.DEFAULT_GOAL := campaign

PYTHON ?= python3
VENV := .venv
CONFIG ?= config/config.yaml
CORES ?= all
# pytest-xdist workers of the tests, a test file to a worker (a file's module fixtures are
# built once; the shared tiny campaign once for all workers, under a file lock). Not --dist loadgroup: with pytest 9
# xdist 3.8's groups are silently ignored (it renames items' _nodeid, which nodeid no longer reads).
TEST_WORKERS ?= 2
SNAKEMAKE := $(VENV)/bin/snakemake
SNAKEMAKE_FLAGS := --configfile $(CONFIG) --cores $(CORES) --rerun-incomplete --keep-going --printshellcmds
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: campaign campaign-slurm study report-archive status test test-all test-durations docs lint bench bench-treadmill bench-fields split-halves error-bar-coverage bed-modes pilot verify setup yade venv dry-run

setup: yade venv

# YADE runs under Debian's own python3, outside the venv: install it system-wide when missing.
yade:
	@if ! command -v yade >/dev/null 2>&1; then \
	  echo "Installing YADE from Debian (apt-get install -y yade)..."; \
	  $(SUDO) apt-get update -qq && $(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq yade; \
	fi

venv: $(VENV)/.installed

$(VENV)/.installed: requirements.txt pyproject.toml
	@$(PYTHON) -m venv $(VENV) 2>/dev/null || { \
	  echo "python3 -m venv is missing: installing python3-venv from Debian"; \
	  $(SUDO) apt-get update -qq && $(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-venv; \
	  rm -rf $(VENV); $(PYTHON) -m venv $(VENV); }
	$(VENV)/bin/pip install --quiet --upgrade pip
	$(VENV)/bin/pip install --quiet -r requirements.txt
	PYTHONWARNINGS=ignore $(VENV)/bin/pip install --quiet --no-build-isolation --no-deps -e .
	@touch $@

campaign: setup
	@$(VENV)/bin/python -m workflows.unlock --configfile $(CONFIG)
	@$(VENV)/bin/python -m workflows.retry_failed --configfile $(CONFIG)
	$(SNAKEMAKE) $(SNAKEMAKE_FLAGS)
	@$(VENV)/bin/python -m workflows.status --configfile $(CONFIG) --final
	@echo "Campaign of $(CONFIG) is complete: see results/$$($(VENV)/bin/python -m workflows.describe name $(CONFIG))/"

# The same campaign on a SLURM cluster (profiles/slurm: set partition and account there).
campaign-slurm: setup
	@$(VENV)/bin/python -m workflows.unlock --configfile $(CONFIG)
	@$(VENV)/bin/python -m workflows.retry_failed --configfile $(CONFIG)
	$(SNAKEMAKE) --profile profiles/slurm --configfile $(CONFIG)
	@$(VENV)/bin/python -m workflows.status --configfile $(CONFIG) --final
	@echo "Campaign of $(CONFIG) is complete: see results/$$($(VENV)/bin/python -m workflows.describe name $(CONFIG))/"

# Snakemake's own browsable report of a finished campaign (its figures with captions, the
# project pages, runtimes and provenance), beside the project's: results/<campaign>/report.zip.
report-archive: setup
	$(SNAKEMAKE) --configfile $(CONFIG) --report \
		results/$$($(VENV)/bin/python -m workflows.describe name $(CONFIG))/report.zip

dry-run: setup
	$(SNAKEMAKE) $(SNAKEMAKE_FLAGS) --dry-run

# A convergence study (config/studies/*.yaml): a campaign a rung, each finished run recorded in
# studies/records/<study>/, then study.nc and its page in results/studies/<study>/
# (PUBLISH=1: the page into docs/studies/ too). PROFILE=profiles/slurm: the rungs' jobs on a cluster.
study: setup
	@test -n "$(STUDY)" || { echo "usage: make study STUDY=config/studies/<name>.yaml [CORES=n] [PROFILE=dir]" >&2; exit 2; }
	$(VENV)/bin/python -m workflows.study run $(STUDY) --cores $(CORES) $(if $(PROFILE),--profile $(PROFILE))
	$(if $(PUBLISH),$(VENV)/bin/python -m workflows.study collect $(STUDY) --publish)

# WATCH=1: redrawn in place every 5 s until interrupted.
status: setup
	@$(VENV)/bin/python -m workflows.status --configfile $(CONFIG) $(if $(WATCH),--watch 5)

PYTEST := $(VENV)/bin/python -m pytest -n $(TEST_WORKERS) --dist loadfile --no-loadscope-reorder

# docs/config.md from the schema's descriptions, docs/code.md from the modules' docstrings
# (a test fails when either is stale).
docs: setup
	$(VENV)/bin/python -m workflows.config_reference
	$(VENV)/bin/python -m workflows.code_map

# The fast tier (at most 5 minutes on 2 cores, real YADE): the tests tests/durations.json
# prices within its budget (tests/tiers.py); the rest are marked slow.
test: setup
	$(VENV)/bin/ruff check .
	$(PYTEST) -m "not slow"

# Everything: resilience, the treadmill, similarity, screws, SLURM (.ci/run calls it).
test-all: setup
	$(VENV)/bin/ruff check .
	$(PYTEST)

# The whole suite once with every test's duration, recorded in tests/durations.json: the
# tiers and the files' order follow from it.
test-durations: setup
	$(PYTEST) --durations=0 --durations-min=0 -p no:cacheprovider | tee .pytest-durations.txt
	$(VENV)/bin/python -m tests.tiers .pytest-durations.txt

lint: setup
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(VENV)/bin/lint-imports
	$(VENV)/bin/python -m workflows.config_reference --check
	$(VENV)/bin/python -m workflows.code_map --check
	$(SNAKEMAKE) --configfile $(CONFIG) --lint

# The default campaign's cost and errors, then the bed modes side by side from what
# the bed-modes study has recorded (it runs nothing: `make bed-modes` runs them, for hours).
bench: setup
	$(VENV)/bin/python -m bench.campaign --configfile $(CONFIG) --cores 2
	$(VENV)/bin/python -m studies.bed_modes --report --modes $(BENCH_MODES)

BENCH_MODES ?= fixed-walls fixed-symmetry treadmill-walls treadmill-symmetry treadmill-slab6 treadmill-slab9 treadmill-slab12

# A treadmill run's spheres, DEM throughput and memory against distance driven (10 windows).
bench-treadmill: setup
	$(VENV)/bin/python -m bench.treadmill

# Whether a finished campaign's (CONFIG) within-run standard errors are right, on its own runs.
split-halves: setup
	$(VENV)/bin/python -m studies.split_halves --configfile $(CONFIG)

# How often the runs' error bars hold the truth, on series of known answer.
error-bar-coverage: setup
	$(VENV)/bin/python -m studies.error_bar_coverage

# What binning the fields cost the runs of a finished campaign (CONFIG), from the runs' own CPU times.
bench-fields: setup
	$(VENV)/bin/python -m bench.fields_cost --configfile $(CONFIG)

# The bed modes side by side on studies/bed-modes-case.yaml (hours a run; resumes; records).
bed-modes: setup
	$(VENV)/bin/python -m studies.bed_modes

# One run a speed of a candidate verification design: its cost and standard errors per turn
# (PILOT_FLAGS, e.g. "--grains-across 10 --period-grains 3"; see studies/pilot.py).
pilot: setup
	$(VENV)/bin/python -m studies.pilot --configfile $(CONFIG) $(PILOT_FLAGS)

# The verification campaign: a campaign like any other (a second call resumes it),
# timed, then its cost and its errors against the design's targets. Hours on 2 cores: run it
# in the background (`nohup make verify > verify.log 2>&1 &`).
VERIFY_CONFIG ?= config/verify.yaml
verify: setup
	@started=$$(date +%s); \
	$(MAKE) --no-print-directory campaign CONFIG=$(VERIFY_CONFIG) && \
	$(VENV)/bin/python -m studies.verification --configfile $(VERIFY_CONFIG) --wall-seconds $$(( $$(date +%s) - started ))
