# PH Shape Studio. Two commands set everything up on a fresh Debian 12 machine (root or sudo):
#   make run    install what is missing, build, run the main job
#   make test   install what is missing, build, run every test
# Also: make build (everything into build/), make bench (Google Benchmark, phstudio_bench).

BUILD    ?= build
JOBS     ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release

# Debian packages the build and the tests need.
PACKAGES := g++ cmake make pkg-config libeigen3-dev nlohmann-json3-dev libgtest-dev libgmock-dev libbenchmark-dev \
            emscripten libimgui-dev libstb-dev libglfw3-dev libgl-dev libegl-dev libgl1-mesa-dri libegl-mesa0 xvfb xauth

SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: all deps build test run bench clean update-golden

all: build

# Installs only what is missing, so a machine that has everything asks no registry.
deps:
	@missing=""; for p in $(PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "Installing:$$missing"; \
	  $(SUDO) apt-get update -q && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -q --no-install-recommends $$missing; \
	fi

$(BUILD)/CMakeCache.txt: CMakeLists.txt | deps
	cmake -S . -B $(BUILD) $(CMAKE_FLAGS)

build: deps $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# The studio on the default preset; without a display it renders the scene headless (EGL) and prints
# its summary.
run: build
	$(BUILD)/phstudio

bench: build
	$(BUILD)/phstudio_bench --benchmark_repetitions=9 --benchmark_report_aggregates_only=true

clean:
	rm -rf $(BUILD)

# Regenerates the golden images of the rendering tests (tests/golden/cases.txt) deliberately: review the
# new pictures before committing them.
update-golden: build
	@grep -v '^#' tests/golden/cases.txt | while read name scene view steps; do \
	  env -u DISPLAY $(BUILD)/phstudio render assets/scenes/$$scene.json --out tests/golden/$$name.png \
	    --size 320x240 --steps $$steps --view $$view --panels off > /dev/null || exit 1; \
	  echo "tests/golden/$$name.png"; \
	done
