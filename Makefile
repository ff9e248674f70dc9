# Thin wrapper around CMake + Ninja. `make demo` and `make test` install what they need first.
BUILD_DIR ?= build
BUILD_TYPE ?= Release
PREFIX ?= /usr/local
CMAKE_FLAGS ?=
# ctest runs tests side by side (no test asserts wall-clock time; fixtures keep their order).
CTEST_JOBS ?= $(shell nproc)

.PHONY: all deps configure build demo test install bench bench-trade test-asan test-tsan fuzz clean

all: build

deps:
	@scripts/install-deps.sh

$(BUILD_DIR)/build.ninja:
	cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DCMAKE_INSTALL_PREFIX=$(PREFIX) $(CMAKE_FLAGS)

configure: $(BUILD_DIR)/build.ninja

build: configure
	cmake --build $(BUILD_DIR)

demo: deps build
	$(BUILD_DIR)/examples/lightgraph demo -o demo.exr --preview demo.png

test: deps build
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j$(CTEST_JOBS)

install: build
	cmake --install $(BUILD_DIR)

bench: deps build
	bench/render_vs_vdb_render.sh $(BUILD_DIR)
	$(BUILD_DIR)/bench/bench_lookup $(BUILD_DIR)
	bench/peak_memory.sh $(BUILD_DIR) $(ORIGINAL_MAIN)
	bench/multiple_scattering.sh $(BUILD_DIR)
	scripts/install-python-binding.sh $(BUILD_DIR)
	.venv/bin/python bench/shadow_cache.py
	.venv/bin/python bench/light_cache_file.py

# The speed-accuracy trade against Mitsuba 3 (docs/trade.md; about 11 minutes with the references
# cached in bench/out/trade/cache, about 40 more to render them on a first run).
bench-trade: deps build
	scripts/install-python-binding.sh $(BUILD_DIR)
	.venv/bin/python bench/trade/trade.py

# The C test suite under AddressSanitizer + UndefinedBehaviorSanitizer (LeakSanitizer on).
# -FA python_binding: the CLI tests use the venv's binding as built by `make test`; an
# instrumented library cannot be loaded into an uninstrumented Python.
# intercept_tls_get_addr=0: GCC 12's (and LLVM <= 16's) __tls_get_addr interceptor takes a dynamic
# TLS block that happens to start 16 bytes into a page for a pre-2.25 glibc header and reads a
# bogus range from before it, which LeakSanitizer's tracer then scans and dies on ("Tracer caught
# signal 11", no leak check run) - a crash that depends on where malloc put the block, so it looks
# like a flake. Static TLS and the blocks' heap allocations are still scanned.
ASAN_RUN_OPTIONS := detect_leaks=1:fast_unwind_on_malloc=0:intercept_tls_get_addr=0
export ASAN_RUN_OPTIONS
test-asan: deps
	$(MAKE) BUILD_DIR=build-asan BUILD_TYPE=RelWithDebInfo CMAKE_FLAGS=-DLG_SANITIZE=address build
	ASAN_OPTIONS=$(ASAN_RUN_OPTIONS) LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp UBSAN_OPTIONS=print_stacktrace=1 ctest --test-dir build-asan --output-on-failure -j$(CTEST_JOBS) -L '^(c|cli)$$' -FA python_binding

# The C test suite under ThreadSanitizer, against a oneTBB built with TSan (scripts/build-tsan-tbb.sh):
# TSan sees no synchronisation inside an uninstrumented TBB.
TSAN_TBB := $(CURDIR)/build-tsan/tbb
test-tsan: deps
	scripts/build-tsan-tbb.sh
	$(MAKE) BUILD_DIR=build-tsan BUILD_TYPE=RelWithDebInfo CMAKE_FLAGS="-DLG_SANITIZE=thread -DTBB_DIR=$(TSAN_TBB)/lib/cmake/TBB" build
	LD_LIBRARY_PATH=$(TSAN_TBB)/lib TSAN_OPTIONS="halt_on_error=1 suppressions=$(CURDIR)/tests/tsan.supp" ctest --test-dir build-tsan --output-on-failure -j$(CTEST_JOBS) -L '^c$$'

# libFuzzer harnesses (clang, ASan + UBSan), FUZZ_SECONDS each (default 60).
fuzz: deps
	FUZZ_TARGETS="$(FUZZ_TARGETS)" scripts/fuzz.sh $(FUZZ_SECONDS)

clean:
	rm -rf build build-asan build-tsan build-fuzz
