# motorde: all targets create .venv and install the project into it when needed.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
MOTORDE := $(VENV)/bin/motorde
STAMP  := $(VENV)/.motorde-installed
# numba's machine code for every kernel signature, compiled once at install time (and again after
# a kernel file changes) into motorde/kernels/__pycache__ (or $$NUMBA_CACHE_DIR), so that the first
# run does not spend ~15 s compiling; see motorde/kernels/warm.py and docs/performance.md
WARM   := $(VENV)/.motorde-kernels-warm
KERNEL_SOURCES := $(wildcard motorde/kernels/*.py)
JOBS   ?= -1
RESULTS ?= results
# make reproduce SET="key=value ...": --set overrides for every config (e.g. optimiser.index_sampler=argsort)
SET    ?=
SET_FLAGS := $(foreach s,$(SET),--set $(s))

DCM_CONFIGS := configs/exp1.yaml configs/exp2.yaml configs/exp3.yaml
ALL_CONFIGS := $(wildcard $(DCM_CONFIGS) configs/exp4.yaml configs/benchmarks.yaml configs/cvt_goal_attainment.yaml configs/cvt_mde.yaml)

.PHONY: test test-emulated test-durations test-fast lint reproduce reproduce-quick bench ablations readings stream-robustness venv clean-venv lock portability

# The exact versions every package was tested and the committed results were made with
# (README, "Installing"); LOCKED=0 installs the newest versions pyproject.toml allows instead.
LOCK   := requirements-lock.txt
LOCKED ?= 1

$(STAMP): pyproject.toml $(LOCK)
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	if [ "$(LOCKED)" = 1 ]; then \
	  $(PY) -m pip install --quiet -r $(LOCK) && $(PY) -m pip install --quiet --no-deps -e .; \
	else \
	  $(PY) -m pip install --quiet -e '.[test]'; \
	fi
	touch $(STAMP)

## make lock: re-resolve requirements-lock.txt from pyproject.toml (uv), then `make venv` installs it
lock: $(STAMP)
	$(PY) -m pip install --quiet uv
	$(VENV)/bin/uv pip compile pyproject.toml --extra test --extra dask --universal --fork-strategy fewest \
	  --python-version 3.11 --upgrade -o $(LOCK)

$(WARM): $(STAMP) $(KERNEL_SOURCES)
	$(PY) -m motorde.kernels.warm
	touch $(WARM)

venv: $(STAMP) $(WARM)

# pytest-xdist workers for make test / test-fast: auto = one per core; TEST_WORKERS=0 runs serially
TEST_WORKERS ?= auto

## make test: the whole test suite on every core (about 3 minutes on 2 idle cores)
test: $(STAMP) $(WARM) lint
	$(PY) -m pytest -q -n $(TEST_WORKERS)

## make lint: ruff with the rule set of pyproject.toml ([tool.ruff.lint]); make test runs it first
lint: $(STAMP)
	$(VENV)/bin/ruff check --quiet .

## make test-emulated: the whole suite as the CPU level below this machine's computes (numpy's
## dispatch and glibc's function variants of that level; CPU_LEVEL=x86-64-v2 names a lower one;
## docs/reproduction.md section 7)
test-emulated: $(STAMP) $(WARM)
	$(PY) scripts/emulate.py $(if $(CPU_LEVEL),--target $(CPU_LEVEL)) -- $(PY) -m pytest -q -n $(TEST_WORKERS)

## make test-durations: the whole suite, storing each test's duration in tests/durations.json (the
## order in which the xdist workers take the test groups, longest first; tests/conftest.py)
test-durations: $(STAMP) $(WARM)
	$(PY) -m pytest -q -n $(TEST_WORKERS) --store-durations

## make test-fast: skip the slow cross-checks
test-fast: $(STAMP) $(WARM) lint
	$(PY) -m pytest -q -n $(TEST_WORKERS) -m "not slow"

## make reproduce: every config at full scale, then the statistics report
reproduce: $(STAMP) $(WARM)
	@for c in $(ALL_CONFIGS); do \
	  echo "== $$c"; $(MOTORDE) run $$c --out $(RESULTS) --jobs $(JOBS) $(SET_FLAGS) || exit 1; \
	done
	$(MOTORDE) stats $(RESULTS)

## make reproduce-quick: every config at 2 seeds into results-quick/ (the CI batch)
reproduce-quick: $(STAMP) $(WARM)
	@for c in $(ALL_CONFIGS); do \
	  echo "== $$c"; $(MOTORDE) run $$c --out results-quick --seeds 2 --jobs $(JOBS) --quiet || exit 1; \
	done
	$(MOTORDE) stats results-quick

## make portability: every config at full scale as the CPU level below this machine's computes
## (numpy's dispatch, glibc's function variants, numba's generic target), compared with $(RESULTS)
## run by run and claim by claim against the documented bounds (docs/reproduction.md, section 7);
## resumable; about twice `make reproduce` plus one cold compile of the kernels.
## CPU_LEVEL=x86-64-v2 names a lower level than the one just below (the results go to $(RESULTS)-<level>)
CPU_LEVEL ?=
portability: $(STAMP) $(WARM)
	$(PY) scripts/portability.py --results $(RESULTS) --out $(RESULTS)-$(if $(CPU_LEVEL),$(CPU_LEVEL),emulated) \
	  $(if $(CPU_LEVEL),--target $(CPU_LEVEL)) --numba-generic --jobs $(JOBS)

## make bench: performance figures, written to results/bench.json (each script merges its own key;
## results/ is created when missing, so this works from a fresh clone)
bench: $(STAMP) $(WARM)
	@mkdir -p results
	@for b in bench/bench_*.py; do echo "== $$b"; $(PY) $$b || exit 1; done

## make ablations: one reading option changed at a time from Exp 1 (docs/ablations/)
ABLATION_OPTIONS := optimiser.violation_measure=count memory.reevaluate=false controller.timing=delayed \
  controller.acceleration=difference controller.acceleration=plant controller.p1p6_sign=printed \
  controller.u_max=30 controller.u_max=48 controller.u_min=-36 plant.clip_u=true window.constraint_u=raw \
  optimiser.bounds_handling=clip optimiser.bounds_handling=reflect optimiser.bounds_handling=resample \
  decision.set=population filter.kind=none filter.kind=two_tap filter.init=zero memory.seed_previous=raw \
  window.quadrature=trapezoid optimiser.ranking=j1 optimiser.tie_rule=parent \
  optimiser.current_to_rand_bin_base=best optimiser.survival=j1 decision.rule=min_j1
ablations: $(STAMP) $(WARM)
	$(PY) scripts/ablate_dc.py --base configs/exp1.yaml --seeds 5 --variant current-to-rand/1 --variant best/1/bin \
	  --out $(RESULTS)/ablations $(foreach o,$(ABLATION_OPTIONS),--option $(o))
	cp $(RESULTS)/ablations/exp1_ablation.md docs/ablations/exp1_dc_options.md

## make readings: the reading-robustness study (docs/readings.md): screening design, follow-up
## factorial, fitted reading at 30 seeds, under the study file's protocol; outputs in
## results/readings/ and results/paper_fit/, then docs/readings.md's results section written from
## them. Every run is cached by its run key, so after an interruption the same command resumes.
readings: $(STAMP) $(WARM)
	$(MOTORDE) readings configs/readings/study.yaml --jobs $(JOBS) --default-results $(RESULTS)
	$(PY) scripts/readings_doc.py

## make stream-robustness OLD=<folder> NEW=<folder>: every claim verdict and Table 2-8 statistic of two
## results folders side by side (old stream: optimiser.index_sampler=argsort; new: the default), written
## into docs/reproduction.md section 8; neither folder is written
OLD ?= results-argsort
NEW ?= $(RESULTS)
stream-robustness: $(STAMP)
	$(PY) scripts/stream_robustness.py $(OLD) $(NEW) --into docs/reproduction.md

clean-venv:
	rm -rf $(VENV)
