# SPDX-License-Identifier: BSD-3-Clause
# Thin wrapper over CMake. On a fresh Debian 12 machine:
#   make demo   install what is missing, build (Release), run the main job on bundled data
#   make test   install what is missing, build, run every test (ctest)
#   make bench  build and run the Google Benchmark binaries (Release)
# Options: SANITIZE=1 (ASan+UBSan build in build-asan/), WERROR=1, JOBS=N, BUILD_DIR=dir.

JOBS      ?= $(shell nproc)
SANITIZE  ?= 0
WERROR    ?= 0
ifeq ($(SANITIZE),1)
BUILD_DIR  ?= build-asan
BUILD_TYPE ?= RelWithDebInfo
else
BUILD_DIR  ?= build
BUILD_TYPE ?= Release
endif
BENCH_DIR ?= build-bench
DEMO_OUT  ?= out/demo
CMAKE_FLAGS = -G Ninja -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) \
              -DCOOPMAP_SANITIZE=$(if $(filter 1,$(SANITIZE)),ON,OFF) \
              -DCOOPMAP_WERROR=$(if $(filter 1,$(WERROR)),ON,OFF)

.PHONY: all deps configure build test demo bench format format-check clean

all: build

deps:
	@scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD_DIR) $(CMAKE_FLAGS) > $(BUILD_DIR).configure.log 2>&1 || \
	  { cat $(BUILD_DIR).configure.log; exit 1; }

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	@LSAN_OPTIONS=suppressions=$(CURDIR)/scripts/lsan.supp \
	  ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS) --timeout 600

demo: build
	@scripts/demo.sh $(BUILD_DIR)/bin $(DEMO_OUT)

bench: deps
	@cmake -S . -B $(BENCH_DIR) -G Ninja -DCMAKE_BUILD_TYPE=Release \
	  -DCOOPMAP_BUILD_BENCHMARKS=ON -DCOOPMAP_BUILD_TESTS=OFF > $(BENCH_DIR).configure.log 2>&1 || \
	  { cat $(BENCH_DIR).configure.log; exit 1; }
	@cmake --build $(BENCH_DIR) -j $(JOBS)
	@scripts/bench.sh $(BENCH_DIR)/bin

format:
	@git ls-files '*.cpp' '*.h' | xargs clang-format -i

format-check:
	@git ls-files '*.cpp' '*.h' | xargs clang-format --dry-run --Werror

clean:
	rm -rf build build-asan $(BENCH_DIR) *.configure.log
