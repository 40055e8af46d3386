# Thin wrapper over CMake presets: the two commands of the README, plus check, deb, bench, fuzz, clean.
.PHONY: run test check bench fuzz clean deps deb

# `make test` builds the ASan/UBSan tree once and runs every test in it, the fuzz corpora replayed
# included (tests/fuzz), TEST_JOBS at a time: one computing test per core (the test preset's CPU
# slots, tests/CMakeLists.txt) and up to four beside them that mostly wait on a clock; the tests
# labelled `serial` run alone. `make check` is the edit-compile-test loop: the same tree, only the
# `unit` label (GoogleTest cases and corpus replays). `make fuzz` builds the libFuzzer targets with
# clang and mutates for FUZZ_SECONDS each.
TEST_JOBS ?= $(shell echo $$(( $$(nproc) + 4 )))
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
	ctest --preset test -j $(TEST_JOBS)

check: deps
	cmake --preset test >/dev/null
	cmake --build --preset test
	ctest --preset test -j $(TEST_JOBS) -L unit

# `make deb`: a release tree of prefix /usr (build/deb; a package's paths are fixed when the tree is
# configured) packaged by CPack's DEB generator (packaging/) into build/deb/uvdose_<version>_<arch>.deb.
deb: deps
	cmake --preset deb >/dev/null
	cmake --build --preset deb
	cd build/deb && cpack -G DEB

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
