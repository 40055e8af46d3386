# Thin wrapper over CMake presets: the two commands of the README, plus bench, fuzz and clean.
.PHONY: run test bench fuzz clean deps

# Seconds per fuzz target: a smoke run in `make test` (8 targets, well under a minute), longer in `make fuzz`.
FUZZ_SMOKE_SECONDS ?= 3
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
	scripts/run-fuzz build/fuzz $(FUZZ_SMOKE_SECONDS)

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
