# Two commands do all the set-up on a bare Debian 12 machine:
#   make demo   install what is missing, build, run the embedded demo into ./out
#   make test   install what is missing, build, run the whole test suite
DEPS := cmake ninja-build g++ pkg-config libeigen3-dev libtbb-dev libcli11-dev \
        libgtest-dev libgmock-dev libbenchmark-dev libopenmesh-dev \
        libopenvdb-dev libboost-iostreams-dev libtomlplusplus-dev \
        libopenexr-dev libpng-dev
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
BUILD_DIR ?= build
JOBS ?= 2

.PHONY: all deps configure build demo test sanitize bench clean

all: build

deps:
	@missing=""; \
	for p in $(DEPS); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q 'install ok installed' || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  $(SUDO) apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -q --no-install-recommends $$missing; \
	fi

configure: deps
	cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=Release

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

demo: build
	$(BUILD_DIR)/apps/skelmorph/skelmorph run --out out

test: build
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS)

# The whole suite under AddressSanitizer (with LeakSanitizer) and UndefinedBehaviorSanitizer.
SAN_FLAGS := -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
sanitize: deps
	cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSKELMORPH_BUILD_BENCH=OFF \
	  -DCMAKE_CXX_FLAGS="$(SAN_FLAGS)" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined"
	cmake --build build-asan -j $(JOBS)
	ctest --test-dir build-asan --output-on-failure -j $(JOBS) --timeout 900

bench: build
	$(BUILD_DIR)/bench/skelmorph_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

clean:
	rm -rf $(BUILD_DIR) build-asan out
