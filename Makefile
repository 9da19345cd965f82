# Entry points. `make demo` and `make test` do all the set-up on a fresh Debian 12 machine.
BUILD ?= build
JOBS  ?= $(shell nproc)

.PHONY: deps configure build demo test clean

deps:
	@scripts/install-deps

$(BUILD)/CMakeCache.txt: | deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

configure: deps $(BUILD)/CMakeCache.txt

build: configure
	cmake --build $(BUILD) -j $(JOBS)

# Exit 1 is a run that stopped short with its reason and its converged increments on disk
# (README, Status); bad input (2) or a crash still fails the target.
demo: build
	@$(BUILD)/ets run cases/mcc_die.toml; rc=$$?; \
	if [ $$rc -eq 1 ]; then echo "demo: the run stopped short; see results/mcc_die/summary.json"; fi; \
	[ $$rc -le 1 ]

# ctest runs $(JOBS) test processes at once: each kernel on one thread, so that they do not
# wait on each other's cores (the [parallel] test sets its own thread counts).
test: build
	cd $(BUILD) && OMP_NUM_THREADS=1 ctest --output-on-failure -j $(JOBS)

clean:
	rm -rf $(BUILD)
