# Two commands for a fresh Debian 12 machine: `make run` and `make test`.
# The catkin workspace lives in build/.ws/ (ignored by git); the package is linked into build/.ws/src.
SHELL := /bin/bash
WS := $(CURDIR)/build/.ws
JOBS ?= 2
CATKIN_ARGS := -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCATKIN_ENABLE_TESTING=ON
BIN := $(WS)/devel/lib/e2dc
RUN_ARGS ?=
FUZZ_SECONDS ?= 60
SOAK_SECONDS ?= 1800
SOAK_SEED ?= 21

.PHONY: deps build run train test test-stress unit bench study study-humanoid fuzz soak format format-check clean settings-table

deps:
	@bash scripts/install_deps.sh

# catkin caches the test environment at configure time and only puts paths that exist into it:
# create the devel library folders first, or rostests would not find the generated messages.
$(WS)/src/e2dc:
	@mkdir -p $(WS)/src $(WS)/devel/lib/python3/dist-packages $(WS)/devel/lib/pkgconfig
	@ln -sfn $(CURDIR) $(WS)/src/e2dc

build: deps $(WS)/src/e2dc
	cd $(WS) && catkin_make $(CATKIN_ARGS) -j$(JOBS)

# The main job: the ROS stack on the cart-pole when it is built, else the single-process trainer.
run: build
	@bash scripts/run_main.sh $(RUN_ARGS)

# The single-process trainer. Give it a preset: RUN_ARGS="--config config/presets/smoke.yaml"
# (17 s), or a task and config/presets/quick.yaml (about 3 minutes per run on one core); without
# one it runs the cart-pole at the paper's network sizes for 100K steps, which takes hours here.
train: build
	$(BIN)/e2dc_train $(RUN_ARGS)

test: build
	cd $(WS) && catkin_make $(CATKIN_ARGS) -j$(JOBS) tests
	@rm -rf $(WS)/build/test_results/e2dc
	-cd $(WS) && catkin_make $(CATKIN_ARGS) -j1 run_tests
	-E2DC_WS=$(WS) CATKIN_ARGS="$(CATKIN_ARGS)" JOBS=$(JOBS) bash scripts/install_space_test.sh $(WS)/build/test_results/e2dc
	-@bash scripts/fuzz.sh 20 $(WS)/build/test_results/e2dc
	-/usr/bin/python3 scripts/readme_recipes_test.py $(WS)/build/test_results/e2dc
	-/usr/bin/python3 scripts/slurm_study_test.py $(WS)/build/test_results/e2dc
	@/usr/bin/python3 scripts/test_summary.py $(WS)/build/test_results

# make test with a busy loop on one of the two cores beside it (scripts/with_cpu_hog.sh), so that
# a test bound to timing fails here rather than by chance in CI.
test-stress:
	bash scripts/with_cpu_hog.sh $(MAKE) test

# libFuzzer with ASan and UBSan over the file readers, the config parser and the message
# conversions, FUZZ_SECONDS per target (fuzz/, scripts/fuzz.sh).
fuzz: build
	bash scripts/fuzz.sh $(FUZZ_SECONDS)

# The chaos soak for SOAK_SECONDS (default 30 minutes) of random kill -9 of the stack's nodes,
# with the checks of make test's bounded version after each, and a report (scripts/soak.sh).
soak: build
	bash scripts/soak.sh $(SOAK_SECONDS) $(SOAK_SEED)

bench: build
	$(BIN)/e2dc_bench --benchmark_counters_tabular=true $(BENCH_ARGS)
	$(BIN)/e2dc_scene_bench --benchmark_counters_tabular=true
	@bash scripts/stack_bench.sh auto float
	@bash scripts/stack_bench.sh auto bfloat16

# The learning study of docs/results.md (scripts/run_study.sh: 75 runs, two at a time, 84 minutes
# at 33e2610 on the 2-core machine; resumable; runs in .study/, the report in docs/study/). STUDY_ARGS go to scripts/study.py, e.g.
# STUDY_ARGS=--report-only.
study: build
	bash scripts/run_study.sh $(STUDY_ARGS)

# The Humanoid study of docs/results.md (scripts/run_humanoid_study.sh: 15 runs of 200K steps, one
# at a time at nice 19, on a binary built from a pinned commit in a tree of its own; resumable;
# each finished run committed to docs/study-humanoid/runs/). STUDY_ARGS go to scripts/study.py.
study-humanoid:
	bash scripts/run_humanoid_study.sh $(STUDY_ARGS)

# docs/parameters.md's table, from the core's settings table (settings_test checks them).
settings-table: build
	bash scripts/update_settings_table.sh

format:
	clang-format -i $$(git ls-files '*.cpp' '*.h' '*.c')

format-check:
	clang-format --dry-run --Werror $$(git ls-files '*.cpp' '*.h' '*.c')

clean:
	rm -rf $(WS)
