# Thin wrapper over CMake presets: the two commands of the README, plus bench and clean.
.PHONY: run test bench clean deps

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

bench: deps
	cmake --preset bench >/dev/null
	cmake --build --preset bench
	scripts/run-bench build/bench

clean:
	rm -rf build
