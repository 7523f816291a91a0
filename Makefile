# powderpack: `make study` (the method end to end, about 50 minutes on 2 cores) and
# `make test` set everything up on a fresh machine: a venv with pinned dependencies
# (pyproject.toml) and the LAMMPS plugin. `make study STUDY=studies/quick.csv` is the
# full reproduction (69 runs, 87.7 core-hours expected).
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
SITE = $(shell $(PY) -c "import lammps, os; print(os.path.dirname(lammps.__file__))")
PLUGIN := build/laws/powderpack.so
LAW_SOURCES := $(shell find laws -name '*.h' -o -name '*.cpp') laws/CMakeLists.txt
JOBS ?= 2
RANKS ?= 1
# ROWS='a_*' runs only the matching rows of a table (powderpack batch --rows)
ROWS ?=
BATCH_OPTS = --jobs $(JOBS) --ranks $(RANKS) $(if $(ROWS),--rows '$(ROWS)')
# the default table is small (6 runs); studies/quick.csv is the full reproduction
STUDY ?= studies/demo.csv
# a user's runs go to an untracked folder; OUT=results/quick continues the committed table
OUT ?= runs/$(basename $(notdir $(STUDY)))

# the committed results that figures and report draw
RESULTS ?= results/quick/results.csv
# the compared table (the quick preset with gamma kept): its set III in Fig. 3 and its RMS in
# the report, if it exists
PREVIOUS ?= results/quick_v1/results.csv
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: all venv plugin test test-fast study structure figures report bench clean capture-check convergence paper-cost quick-cost cost-check psd-shape tangential-form yade sensitivity validate-stiffness validate-stiffness-at-speed fine-box

all: test

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[test]"
	touch $@

venv: $(VENV)/.installed

$(PLUGIN): $(VENV)/.installed $(LAW_SOURCES)
	cmake -S laws -B build/laws -DLAMMPS_SITE=$(SITE) -DMPI_INCLUDE=$(abspath $(VENV))/include >/dev/null
	cmake --build build/laws -j2 >/dev/null
	touch $@

plugin: $(PLUGIN)

test: $(PLUGIN)
	$(PY) -m pytest -q -rs

# the NumPy-only tier, under a minute: no LAMMPS, MPI or YADE, no slow test (markers in
# pyproject.toml); needs no plugin build
test-fast: $(VENV)/.installed
	$(PY) -m pytest -q -rs -m "not lammps and not mpi and not yade and not slow"

# the table and the figures (Figs. 1-3 in OUT/figures) are made even when some rows failed
# or were interrupted; the exit status tells
study: $(PLUGIN)
	$(VENV)/bin/powderpack batch $(STUDY) $(BATCH_OPTS) --out $(OUT); status=$$?; \
	  $(VENV)/bin/powderpack table $(OUT)/results.csv; \
	  $(PY) -m analysis.post.figures --results $(OUT)/results.csv --out $(OUT)/figures; exit $$status

CONVERGENCE ?= results/convergence/results.csv
# the convergence study (gamma kept) checks the softening of the gamma-kept quick table, so
# its quick rows are marked at that table's Y_used/Y; sample a's scale with gamma kept (the
# rule of analysis.model.presets.auto_stiffness_scale under adhesion-scaling none) was run
# in the convergence study only (studies/convergence.csv, a_S0.05_box5.5)
CONVERGENCE_QUICK ?= $(PREVIOUS)
QUICK_SCALES ?= a=0.05

# the committed runs whose structure (powderpack structure) is measured and drawn
STRUCTURE_RUNS ?= $(patsubst %/result.json,%,$(wildcard $(foreach s,quick convergence psd_shape tangential_form checkpoint_fix,results/$(s)/*/result.json)))

# structure.json beside each run's result.json: coordination, radical Voronoi local Phi, g(r)
structure: $(VENV)/.installed
	$(VENV)/bin/powderpack structure $(STRUCTURE_RUNS) >/dev/null

# the committed tables of released runs (studies/release_small_box.csv, make adhesion-number,
# make pouring): their figures
# (python -m analysis.post.pouring, fig_<folder>_ad and _size) and a report section each
POURING_TABLES ?= $(wildcard results/release_small_box/results.csv results/adhesion_number/results.csv results/pouring/results.csv)
# the classic-JKR variant of the quick table, beside it (analysis.post.variant)
CJKR ?= results/quick_cjkr/results.csv
CJKR_OPTS = --variant $(CJKR) --label "classic JKR" --reference $(RESULTS) --reference-label "paper's JKR"

figures: $(VENV)/.installed structure
	$(PY) -m analysis.post.figures --results $(RESULTS) --out figures \
	  $(if $(wildcard $(CONVERGENCE)),--convergence $(CONVERGENCE)) --quick-scales '$(QUICK_SCALES)' \
	  $(if $(wildcard $(CONVERGENCE_QUICK)),--convergence-quick $(CONVERGENCE_QUICK)) \
	  $(if $(wildcard $(PREVIOUS)),--previous $(PREVIOUS))
	$(PY) -m analysis.post.figures_structure --out figures
	$(foreach t,$(POURING_TABLES),$(PY) -m analysis.post.pouring --results $(t) --out figures &&) true
	$(if $(wildcard $(CJKR)),$(PY) -m analysis.post.variant $(CJKR_OPTS) --figure figures/fig_quick_cjkr.png > /dev/null)

report: figures
	$(PY) -m analysis.post.report --results $(RESULTS) --out docs/results.md --figures figures \
	  --convergence $(CONVERGENCE) --quick-scales '$(QUICK_SCALES)' \
	  $(if $(wildcard $(CONVERGENCE_QUICK)),--convergence-quick $(CONVERGENCE_QUICK)) \
	  $(if $(wildcard $(PREVIOUS)),--previous $(PREVIOUS)) $(foreach t,$(POURING_TABLES),--pouring $(t))
	$(if $(wildcard $(CJKR)),$(PY) -m analysis.post.variant $(CJKR_OPTS) --out results/quick_cjkr/summary.csv \
	  --markdown docs/results.md --target quick-cjkr > /dev/null)

# the time-step capture check of docs/study.md for two pairs (equal fines; fine on coarse)
capture-check: $(PLUGIN)
	$(VENV)/bin/powderpack capture --d1 4 --d2 4
	$(VENV)/bin/powderpack capture --d1 2 --d2 10

clean:
	rm -rf build

# speed of our law against LAMMPS's native granular styles (prints ratios, writes benchmarks/results.csv)
bench: $(PLUGIN)
	$(PY) benchmarks/bench.py
	@if command -v yade >/dev/null 2>&1; then $(PY) benchmarks/bench_yade.py; \
	  else echo "bench: yade is not installed, so no YADE row (make yade)"; fi

# Debian's YADE 2023.02a, the independent engine of docs/validation.md; nothing else needs it
yade:
	@command -v yade >/dev/null 2>&1 || { $(SUDO) apt-get update && $(SUDO) apt-get install -y yade; }
	@yade --version 2>/dev/null | grep -i "yade version"

# extrapolated cost of the paper preset (needs a finished quick jkr+vdw run for the bed speed)
paper-cost: $(PLUGIN)
	$(PY) benchmarks/paper_cost.py --results results/quick --out results/paper_cost.json

# the quick table's stiffness scale, time step and expected cost per row under an adhesion
# scaling rule (from the measured cost of finished runs; runs nothing), on JOBS cores
ADHESION_SCALING ?= similar
COST_STUDY ?= studies/quick.csv
COST_OUT = $(if $(filter command line environment,$(origin OUT)),$(OUT),runs/quick)
quick-cost: $(PLUGIN)
	$(VENV)/bin/powderpack batch $(COST_STUDY) --dry-run --jobs $(JOBS) --set adhesion-scaling=$(ADHESION_SCALING) --out $(COST_OUT)
	@echo "quick-cost: 'at most' is the cost if every row left runs to its time limit (none relaxes sooner)"

# how well the dry-run prices a row: each finished quick row priced from every other run
cost-check:
	$(PY) benchmarks/cost_check.py --results results/quick --markdown docs/results.md

# does the U-shaped exact PSD fit raise Phi? samples e and i with the single-peaked fit (resumable)
psd-shape: $(PLUGIN)
	$(VENV)/bin/powderpack batch studies/psd_shape.csv $(BATCH_OPTS) --out results/psd_shape
	$(VENV)/bin/powderpack table results/psd_shape/results.csv

# does the displacement form of Eq. 5 (energy from stiffness changes) change Phi? (resumable)
tangential-form: $(PLUGIN)
	$(VENV)/bin/powderpack batch studies/tangential_form.csv $(BATCH_OPTS) --out results/tangential_form
	$(VENV)/bin/powderpack table results/tangential_form/results.csv

# which open choice of the model sets the adhesive plateau: one choice changed at a time,
# 3 seeds, samples i, e, d in the small box (resumable; the cost is printed first)
sensitivity: $(PLUGIN)
	$(VENV)/bin/powderpack batch studies/sensitivity.csv $(BATCH_OPTS) --out results/sensitivity
	$(PY) -m analysis.post.sensitivity --results results/sensitivity/results.csv \
	  --out results/sensitivity/summary.csv --figure figures/fig_sensitivity.png \
	  --markdown docs/results.md

# softening validated at the real Y: S = 1 against the quick S with the adhesion scaled and
# (the sensitivity table's default cell) kept; paired per seed (resumable)
validate-stiffness: $(PLUGIN)
	$(VENV)/bin/powderpack batch studies/stiffness_validation.csv $(BATCH_OPTS) --out results/stiffness_validation
	$(PY) -m analysis.post.sensitivity --reference realY --choices realY,similar,default,gamma0.0032 \
	  --results results/stiffness_validation/results.csv \
	  $(if $(wildcard results/sensitivity/results.csv),--results results/sensitivity/results.csv) \
	  --out results/stiffness_validation/summary.csv --figure figures/fig_stiffness_validation.png \
	  --markdown docs/results.md --target validate-stiffness

# the same at speed: the real Y released at U0 = 1 m/s against the quick rule's u1 rows of
# the small-box release table (the same particles per seed; resumable)
validate-stiffness-at-speed: $(PLUGIN)
	$(VENV)/bin/powderpack batch studies/stiffness_validation.csv $(BATCH_OPTS) --out results/stiffness_validation --rows '*_realY-u1_*'
	$(VENV)/bin/powderpack batch studies/release_small_box.csv $(BATCH_OPTS) --out results/release_small_box --rows 'i_u1_s[12],d_u1_s[12]'
	$(PY) -m analysis.post.sensitivity --reference realY-u1 --choices realY-u1,u1 \
	  --results results/stiffness_validation/results.csv --results results/release_small_box/results.csv \
	  --out results/stiffness_validation/summary_at_speed.csv --figure figures/fig_stiffness_at_speed.png \
	  --markdown docs/results.md --target validate-stiffness-at-speed

# can the fine samples use a smaller bed (box 4.5 or 6 <d>, bed 6 or 10 <d>)? sample c, 3 seeds each (resumable)
fine-box: $(PLUGIN)
	$(VENV)/bin/powderpack batch studies/fine_box.csv $(BATCH_OPTS) --out results/fine_box
	$(PY) -m analysis.post.sensitivity --reference box6 --choices box6,box4.5,box4.5bed10,box6bed6 \
	  --results results/fine_box/results.csv --out results/fine_box/summary.csv \
	  --figure figures/fig_fine_box.png --markdown docs/results.md --target fine-box

# stiffness/box convergence of the quick preset (long: hours; resumable)
convergence: $(PLUGIN)
	$(VENV)/bin/powderpack batch studies/convergence.csv $(BATCH_OPTS) --out results/convergence
	$(VENV)/bin/powderpack table results/convergence/results.csv

# how the powder is poured (docs/protocol.md, "Release speed"): into runs/<table> unless
# OUT= is given (resumable; the cost is printed first)
.PHONY: adhesion-number pouring release-small-box
POUR_OUT = $(if $(filter command line environment,$(origin OUT)),$(OUT),runs/$(1))

# the adhesion-number map: beds of one size, d = 5-50 um, U0 = 0-3 m/s, sets II and III;
# Phi against Ad (fig_adhesion_number_ad.png), Phi and Z against Ad with the cells of equal
# Ad paired (fig_adhesion_number.png), into <out>/figures; `make figures report` draws the
# committed tables' figures into figures/ and writes their sections
adhesion-number: $(PLUGIN)
	$(VENV)/bin/powderpack batch studies/adhesion_number.csv $(BATCH_OPTS) --out $(call POUR_OUT,adhesion_number); \
	  status=$$?; $(PY) -m analysis.post.pouring --results $(call POUR_OUT,adhesion_number)/results.csv --out $(call POUR_OUT,adhesion_number)/figures \
	  && $(PY) -m analysis.post.adhesion_map --results $(call POUR_OUT,adhesion_number)/results.csv \
	  --ad adhesion_number_material --figure $(call POUR_OUT,adhesion_number)/figures/fig_adhesion_number.png; exit $$status

# the release speed in the small box: samples i and d, set III, U0 = 0, 0.3, 1, 3 m/s, seeds
# 1-3 (the particles of the stiffness validation), and i, e, d at terminal speed with drag;
# Phi against Ad and <d>
release-small-box: $(PLUGIN)
	$(VENV)/bin/powderpack batch studies/release_small_box.csv $(BATCH_OPTS) --out $(call POUR_OUT,release_small_box); \
	  status=$$?; $(PY) -m analysis.post.pouring --results $(call POUR_OUT,release_small_box)/results.csv --out $(call POUR_OUT,release_small_box)/figures; \
	  exit $$status

# the size trend under pouring: samples c, d, e, g, i released at U0 = 0-1.5 m/s and at
# terminal speed with drag; Phi against <d> per rule with its Eq. 12 fit and RMS to the
# experiment (<out>/figures/fig_pouring_size.png)
pouring: $(PLUGIN)
	$(VENV)/bin/powderpack batch studies/pouring.csv $(BATCH_OPTS) --out $(call POUR_OUT,pouring); \
	  status=$$?; $(PY) -m analysis.post.pouring --results $(call POUR_OUT,pouring)/results.csv --out $(call POUR_OUT,pouring)/figures; \
	  exit $$status

# classic JKR (adhesion jkr, with hysteresis) on all nine samples, sets II and III: a named
# variant beside the quick table (docs/model.md, "Classic JKR"), paired by seed with it and
# fitted on the same samples (summary.csv, figures/fig_quick_cjkr.png); into runs/quick_cjkr
# unless OUT= is given (OUT=results/quick_cjkr continues the committed one)
.PHONY: quick-cjkr
quick-cjkr: $(PLUGIN)
	$(VENV)/bin/powderpack batch studies/quick_cjkr.csv $(BATCH_OPTS) --out $(call POUR_OUT,quick_cjkr); \
	  status=$$?; $(VENV)/bin/powderpack table $(call POUR_OUT,quick_cjkr)/results.csv; \
	  $(PY) -m analysis.post.variant $(CJKR_OPTS:$(CJKR)=$(call POUR_OUT,quick_cjkr)/results.csv) \
	    --out $(call POUR_OUT,quick_cjkr)/summary.csv --figure $(call POUR_OUT,quick_cjkr)/figures/fig_quick_cjkr.png; \
	  exit $$status
