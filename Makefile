# Thin wrapper over CMake presets; README.md documents the two set-up commands.
PRESET ?= default
BUILD  := build/$(PRESET)
JOBS   ?= $(shell nproc)

.PHONY: deps build demo check release asan fuzz bench format clean

deps:
	scripts/install-deps

build: deps
	cmake --preset $(PRESET)
	cmake --build --preset $(PRESET) -j $(JOBS)

# The main job on the simulated default unit (no hardware needed).
demo: build
	$(BUILD)/firmware_host/procam plan --unit hw/units/default.yaml
	$(BUILD)/firmware_host/procamd --unit hw/units/default.yaml --simulate --out out

# The test suite (everything but benchmarks; hardware tests skip without devices).
check: build
	ctest --preset $(PRESET) -j $(JOBS)

asan:
	$(MAKE) check PRESET=asan

# The libFuzzer harnesses (tests/fuzz; docs/limits.md, "Fuzzing"): clang 16 with ASan and UBSan,
# each harness FUZZ_TIME seconds on its seed corpus, one after another; fails on any finding.
FUZZ_TIME ?= 60
fuzz: deps
	cmake --preset fuzz
	cmake --build --preset fuzz -j $(JOBS)
	FUZZ_TIME=$(FUZZ_TIME) scripts/fuzz

release: deps
	cmake --preset release
	cmake --build --preset release -j $(JOBS)

bench: release
	ctest --preset release -L bench -V

format:
	git ls-files '*.cpp' '*.hpp' | xargs clang-format -i

clean:
	rm -rf build
