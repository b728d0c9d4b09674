# motorde: all targets create .venv and install the project into it when needed.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
MOTORDE := $(VENV)/bin/motorde
STAMP  := $(VENV)/.motorde-installed
JOBS   ?= -1
RESULTS ?= results

DCM_CONFIGS := configs/exp1.yaml configs/exp2.yaml configs/exp3.yaml
ALL_CONFIGS := $(wildcard $(DCM_CONFIGS) configs/exp4.yaml configs/benchmarks.yaml configs/cvt_goal_attainment.yaml configs/cvt_mde.yaml)

.PHONY: test test-fast reproduce reproduce-quick bench venv clean-venv

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

venv: $(STAMP)

## make test: the whole test suite (well under 10 minutes on 2 cores)
test: $(STAMP)
	$(PY) -m pytest -q

## make test-fast: skip the slow cross-checks
test-fast: $(STAMP)
	$(PY) -m pytest -q -m "not slow"

## make reproduce: every config at full scale, then the statistics report
reproduce: $(STAMP)
	@for c in $(ALL_CONFIGS); do \
	  echo "== $$c"; $(MOTORDE) run $$c --out $(RESULTS) --jobs $(JOBS) || exit 1; \
	done
	$(MOTORDE) stats $(RESULTS)

## make reproduce-quick: every config at 2 seeds into results-quick/ (the CI batch)
reproduce-quick: $(STAMP)
	@for c in $(ALL_CONFIGS); do \
	  echo "== $$c"; $(MOTORDE) run $$c --out results-quick --seeds 2 --jobs $(JOBS) --quiet || exit 1; \
	done
	$(MOTORDE) stats results-quick

## make bench: performance figures, written to results/bench.json
bench: $(STAMP)
	@for b in benchmarks/bench_*.py; do echo "== $$b"; $(PY) $$b || exit 1; done

clean-venv:
	rm -rf $(VENV)
