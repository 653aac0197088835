# Two commands do all the set-up on a bare Debian 12 machine:
#   make demo   install what is missing, build, run the embedded demo into ./out
#   make test   install what is missing, build, run the whole test suite
DEPS := cmake ninja-build g++ pkg-config libeigen3-dev libtbb-dev libcli11-dev \
        libgtest-dev libgmock-dev libbenchmark-dev libopenmesh-dev \
        libopenvdb-dev libboost-iostreams-dev libtomlplusplus-dev libxxhash-dev \
        libopenexr-dev libpng-dev pybind11-dev python3-dev python3-numpy python3-pytest
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
BUILD_DIR ?= build
JOBS ?= 2

FUZZ_DEPS := clang-14 libclang-rt-14-dev
FUZZ_SECONDS ?= 60

.PHONY: all deps fuzz-deps configure build addon-zip demo test dcc-test sanitize-build sanitize tsan fuzz bench bench-peers bench-blender-deform bench-blender-live clean

all: build

# $(call INSTALL_MISSING,packages): apt-get install those of the Debian packages not installed.
INSTALL_MISSING = @missing=""; \
	for p in $(1); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q 'install ok installed' || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  $(SUDO) apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -q --no-install-recommends $$missing; \
	fi

deps:
	$(call INSTALL_MISSING,$(DEPS))
fuzz-deps: deps
	$(call INSTALL_MISSING,$(FUZZ_DEPS))

configure: deps
	cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=Release

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

# The Blender add-on with the compiled module inside, for Preferences > Add-ons > Install
# (docs/dcc.md, "Install from a zip"): writes $(BUILD_DIR)/skelmorph_blender-VERSION.zip,
# the same bytes when built again from the same sources.
addon-zip: configure
	cmake --build $(BUILD_DIR) -j $(JOBS) --target blender_zip

demo: build
	$(BUILD_DIR)/apps/skelmorph/skelmorph run --out out

test: build
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS)

# skelmorph's files in their real client: headless Blender (Debian's blender, installed when
# missing) imports a run's tube with the stock Mesh Cache modifier on its .pc2 and .mdd, the
# skeleton OBJ, a PLY, the VDB sequence and its velocity grid, the EXR previews
# (tests/dcc/blender_check.py); then the Blender add-on installed from the build into a
# temporary prefix: import_scene and blend_selected against the files and the module
# (tests/dcc/addon_check.py). About a minute once Blender is installed.
dcc-test: build
	@command -v blender >/dev/null 2>&1 || { echo "installing Debian packages: blender"; \
	  $(SUDO) apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -q --no-install-recommends blender; }
	tests/dcc/run.sh $(BUILD_DIR)/apps/skelmorph/skelmorph $(BUILD_DIR)

# The SLURM scripts against a real one-node cluster on localhost (tests/farm/farm_test.sh):
# Debian's slurm-wlm and munge (installed when missing), munged, slurmctld and slurmd started
# in the foreground with their own folders, real job arrays, then stopped. As root (through
# sudo otherwise). A few minutes.
FARM_DEPS := slurm-wlm munge
.PHONY: farm-test
farm-test: build
	$(call INSTALL_MISSING,$(FARM_DEPS))
	$(SUDO) tests/farm/farm_test.sh $(BUILD_DIR)/apps/skelmorph/skelmorph

# The whole suite under AddressSanitizer (with LeakSanitizer) and UndefinedBehaviorSanitizer,
# built with clang and libFuzzer's coverage instrumentation (SKELMORPH_FUZZ) so that the same
# build also holds the fuzz targets: `make sanitize fuzz` compiles the code once, not twice (a
# build is the larger part of either on 2 cores). Tests run as they do in `make test`; the
# coverage hooks cost them a little time and change no result.
SAN_DIR := build-asan
sanitize-build: deps fuzz-deps
	@if [ -f $(SAN_DIR)/CMakeCache.txt ] && ! grep -q '^SKELMORPH_FUZZ:BOOL=ON' $(SAN_DIR)/CMakeCache.txt; then \
	  echo "$(SAN_DIR) is an older gcc sanitizer build: removing it"; rm -rf $(SAN_DIR); fi
	CXX=clang++-14 cmake -S . -B $(SAN_DIR) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DSKELMORPH_FUZZ=ON -DSKELMORPH_BUILD_TESTS=ON -DSKELMORPH_BUILD_BENCH=OFF
	cmake --build $(SAN_DIR) -j $(JOBS)
sanitize: sanitize-build
	SKELMORPH_STOP_MS=5000 ctest --test-dir $(SAN_DIR) --output-on-failure -j $(JOBS) --timeout 900

# ThreadSanitizer over the whole suite: the parallel paths are frames in parallel (scene and
# command line tests), the convolution's leaf waves, ring building of long tubes and render
# tiles. Debian's libtbb is not built with TSan and drowns the run in false reports
# (docs/reliability.md): give a TSan-built oneTBB with TSAN_TBB_DIR=/path/lib/cmake/TBB.
TSAN_TBB_DIR ?=
tsan: deps
	cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSKELMORPH_BUILD_BENCH=OFF \
	  $(if $(TSAN_TBB_DIR),-DTBB_DIR=$(TSAN_TBB_DIR)) \
	  -DCMAKE_CXX_FLAGS="-fsanitize=thread -DSKELMORPH_NO_CLONES" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread"
	cmake --build build-tsan -j $(JOBS)
	TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" \
	  SKELMORPH_STOP_MS=10000 ctest --test-dir build-tsan --output-on-failure -j $(JOBS) --timeout 1800

# libFuzzer (clang, with ASan and UBSan) on the scene parser and every reader of user bytes
# (curves, profiles, meshes, .vdb files through render), each for FUZZ_SECONDS from the
# seeds (scenes/, tests/data, tests/fuzz/seeds). Crashes are written to
# $(SAN_DIR)/artifacts; copy each into tests/fuzz/regressions/ once it is fixed.
# $(call FUZZ_RUN,TARGET,more seed folders,more libFuzzer flags). OpenVDB leaks the nodes of
# a corrupt file (suppressed in tests/fuzz/fuzz_vdb.cpp), about 0.8 MB an input: fuzz_vdb runs
# in fork mode (a fresh process every few seconds, or the 4 GiB RSS limit is reached in 3
# minutes) and checks leaks when each process ends, not after each input (3 times slower).
FUZZ_RUN = mkdir -p $(SAN_DIR)/corpus/$(1) $(SAN_DIR)/artifacts && \
	$(SAN_DIR)/tests/fuzz/fuzz_$(1) -max_total_time=$(FUZZ_SECONDS) -timeout=20 -rss_limit_mb=4096 \
	  -print_final_stats=1 $(3) -artifact_prefix=$(SAN_DIR)/artifacts/$(1)- \
	  $(SAN_DIR)/corpus/$(1) $(2) tests/fuzz/seeds/$(1) tests/fuzz/regressions/$(1)
# One rule per target, so that `make -j2 fuzz` (CI) runs two at a time, each still for
# FUZZ_SECONDS.
FUZZ_TARGETS := fuzz-scene fuzz-curve fuzz-profile fuzz-mesh fuzz-user-mesh fuzz-vdb
.PHONY: $(FUZZ_TARGETS)
fuzz: $(FUZZ_TARGETS)
fuzz-scene: sanitize-build
	$(call FUZZ_RUN,scene,scenes)
fuzz-curve: sanitize-build
	$(call FUZZ_RUN,curve,tests/data)
fuzz-profile: sanitize-build
	$(call FUZZ_RUN,profile,)
fuzz-mesh: sanitize-build
	$(call FUZZ_RUN,mesh,)
fuzz-user-mesh: sanitize-build
	$(call FUZZ_RUN,user_mesh,)
fuzz-vdb: sanitize-build
	$(call FUZZ_RUN,vdb,tests/data,-detect_leaks=0 -fork=1)

bench: build
	$(BUILD_DIR)/bench/skelmorph_bench --benchmark_filter=-BM_Process --benchmark_repetitions=5 \
	  --benchmark_report_aggregates_only=true

# Whole processes against the peers' (bench/bench_process.cpp): one table of work, skelmorph,
# peer, ratio (medians of 5 paired runs) and peak memory. VTK (python3-vtk9) for the tube peer.
# Then BM_AxialDeform (bench/bench_deform.cpp): a frame of axial deformation against a memcpy of
# its bytes (vsMemcpy, target 4).
BENCH_PEER_DEPS := python3-vtk9
bench-peers: build
	$(call INSTALL_MISSING,$(BENCH_PEER_DEPS))
	$(BUILD_DIR)/bench/skelmorph_bench '--benchmark_filter=BM_Process|BM_AxialDeform' \
	  --benchmark_format=json \
	  --benchmark_out=$(BUILD_DIR)/bench_peers.json --benchmark_out_format=json >/dev/null
	/usr/bin/python3 bench/peers_table.py $(BUILD_DIR)/bench_peers.json
	@# The kernels against the stored medians of this machine type (bench/baseline_cpp2.json,
	@# docs/performance.md "Stored medians"): prints REGRESSION and fails when one holds.
	/usr/bin/python3 bench/kernel_check.py $(BUILD_DIR)/bench/skelmorph_bench

# skelmorph's axial deformation against Blender's Curve modifier in one headless Blender run
# (bench/blender_deform_peer.py, docs/deform.md): the snake's stretch and flips, a 1e6-vertex
# mesh per frame.
bench-blender-deform: build
	@command -v blender >/dev/null 2>&1 || { echo "bench-blender-deform: blender is not installed (make dcc-test installs it)"; exit 1; }
	PYTHONPATH=$(BUILD_DIR)/python blender -b --factory-startup --python-exit-code 1 \
	  --python bench/blender_deform_peer.py 2>&1 | grep -v -E '^(Blender |Read |$$)'

# The add-on's live tube against Geometry Nodes Curve to Mesh in one headless Blender run
# (bench/blender_live_peer.py, docs/performance.md "Live in Blender"): N = 1e4 points,
# samples = N, a 16-sided tube, the median per frame change over 38 frames; then the live
# convolution preview against Blender's metaballs on the demo's curves
# (bench/blender_convolution_peer.py, "Live convolution preview"; VOXEL= the preview voxel).
# Then a 1e5-vertex mesh following a live blend against the Curve modifier on it
# (bench/blender_live_deform.py, docs/deform.md "Time per frame"): scene.frame_set, its
# parts, the floor, medians of 46. Last, live keys (tests/dcc/live_keys_check.py bench,
# docs/dcc.md "Live keys"): a key point's edit against a frame change and Curve to Mesh's
# edit, each part of an edit alone, and the issue's targets for an edit.
bench-blender-live: build
	@command -v blender >/dev/null 2>&1 || { echo "bench-blender-live: blender is not installed (make dcc-test installs it)"; exit 1; }
	PYTHONPATH=$(BUILD_DIR)/python blender -b --factory-startup --python-exit-code 1 \
	  --python bench/blender_live_peer.py 2>&1 | grep -v -E '^(Blender |Read |Info: |$$)'
	PYTHONPATH=$(BUILD_DIR)/python blender -b --factory-startup --python-exit-code 1 \
	  --python bench/blender_convolution_peer.py 2>&1 | grep -v -E '^(Blender |Read |Info: |$$)'
	PYTHONPATH=$(BUILD_DIR)/python blender -b --factory-startup --python-exit-code 1 \
	  --python bench/blender_live_deform.py 2>&1 | grep -v -E '^(Blender |Read |Info: |$$)'
	@P=$$(mktemp -d); cmake --install $(BUILD_DIR) --prefix $$P/P >/dev/null && \
	  env -u PYTHONPATH blender -b --factory-startup --python-exit-code 1 \
	    --python tests/dcc/live_keys_check.py -- $$P/P bench > $$P/out.txt 2>&1; s=$$?; \
	  grep -E '^(note: n = |FAIL)' $$P/out.txt; [ $$s = 0 ] || tail -20 $$P/out.txt; rm -rf $$P; exit $$s

clean:
	rm -rf $(BUILD_DIR) $(SAN_DIR) build-tsan build-fuzz out
