# Thin wrapper over CMake presets: the two commands of the README, plus bench, fuzz and clean.
.PHONY: run test bench fuzz clean deps

# `make test` runs each fuzz target on its corpus, then a fixed series of mutations (seeded: the
# same inputs everywhere), capped in time; `make fuzz` runs each for FUZZ_SECONDS of new inputs.
FUZZ_SMOKE_RUNS ?= 200
FUZZ_SMOKE_SECONDS ?= 10
FUZZ_SECONDS ?= 300

deps:
	@scripts/install-deps

run: deps
	cmake --preset release >/dev/null
	cmake --build --preset release
	scripts/run-demo build/release

test: deps
	cmake --preset test >/dev/null
	cmake --build --preset test
	ctest --preset test
	cmake --preset fuzz >/dev/null
	cmake --build --preset fuzz
	FUZZ_RUNS=$(FUZZ_SMOKE_RUNS) scripts/run-fuzz build/fuzz $(FUZZ_SMOKE_SECONDS)

bench: deps
	cmake --preset bench >/dev/null
	cmake --build --preset bench
	scripts/run-bench build/bench

fuzz: deps
	cmake --preset fuzz >/dev/null
	cmake --build --preset fuzz
	scripts/run-fuzz build/fuzz $(FUZZ_SECONDS)

clean:
	rm -rf build
