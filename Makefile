# PH Shape Studio. Two commands set everything up on a fresh Debian 12 machine (root or sudo):
#   make run    install what is missing, build, run the main job
#   make test   install what is missing, build, run every test
# Also: make build (everything into build/), make bench (Google Benchmark, phstudio_bench),
#       make figures (the documents' measured figures re-made from build/phstudio: tools/figures.py),
#       make web (the browser demo into build/web/), make serve-web, make bench-web (WebAssembly vs native).

SHELL    := /bin/bash
BUILD    ?= build
JOBS     ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release

# Debian packages the build and the tests need, on a machine that has nothing but git and make (checked
# with ../shared/tools/fresh-machine). The GL ones follow the CMake targets we link: OpenGL::OpenGL is
# libOpenGL.so (libopengl-dev), OpenGL::EGL is libEGL.so (libegl-dev), both with GL/gl.h (libgl-dev); the
# drivers behind them at run time are Mesa's (libgl1-mesa-dri, libegl-mesa0, libglx-mesa0 under Xvfb).
# ca-certificates: npm's registry is reached over TLS. xdotool: the window tests' real mouse and key events
# (tests/test_studio_window.cpp, StudioInput), sent to the studio's window under Xvfb. ffmpeg: the video
# export (render --video, File > Export video, make run without a display) pipes raw frames to its
# `ffmpeg` (libx264), and the video tests count the frames with its `ffprobe`.
PACKAGES := g++ cmake make pkg-config libeigen3-dev nlohmann-json3-dev libgtest-dev libgmock-dev libbenchmark-dev \
            emscripten libimgui-dev libstb-dev libglfw3-dev libopengl-dev libgl-dev libegl-dev \
            libgl1-mesa-dri libegl-mesa0 libglx-mesa0 xvfb xauth xdotool ffmpeg \
            chromium python3 xz-utils ca-certificates clang-14 libclang-rt-14-dev
# Commands that may come from elsewhere than Debian (Node.js's own packages bring npm): installed from
# Debian only when missing.
COMMANDS := npm:npm

# The browser build (web/README.md): Emscripten's CMake toolchain in its own folder, the page in build/web/.
WEB_BUILD := $(BUILD)/web-build
WEB_SRC   := $(BUILD)/third_party
EMENV     := NODE_PATH=/usr/share/nodejs

SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: all deps build test run bench clean update-golden web web-test-deps serve-web bench-web fuzz figures

all: build

# Installs only what is missing, so a machine that has everything asks no registry.
deps:
	@missing=""; for p in $(PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	for c in $(COMMANDS); do command -v $${c%%:*} >/dev/null 2>&1 || missing="$$missing $${c#*:}"; done; \
	if [ -n "$$missing" ]; then \
	  echo "Installing:$$missing"; \
	  $(SUDO) apt-get update -q && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -q --no-install-recommends $$missing; \
	fi

$(BUILD)/CMakeCache.txt: CMakeLists.txt | deps
	cmake -S . -B $(BUILD) $(CMAKE_FLAGS)

build: deps $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS)

# Every test once: a test that fails, fails the run (none is retried).
test: build web web-test-deps
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# The Dear ImGui and Google Benchmark sources em++ compiles (Debian source packages).
$(WEB_SRC)/imgui-1.86/imgui.cpp:
	web/fetch-sources.sh $(WEB_SRC)

$(WEB_BUILD)/CMakeCache.txt: CMakeLists.txt | deps $(WEB_SRC)/imgui-1.86/imgui.cpp
	$(EMENV) emcmake cmake -S . -B $(WEB_BUILD) -DCMAKE_BUILD_TYPE=Release -DPHSTUDIO_IMGUI_DIR=$(abspath $(WEB_SRC))/imgui-1.86 \
	  -DPHSTUDIO_BENCHMARK_DIR=$(abspath $(WEB_SRC))/benchmark-1.7.1 -DPHSTUDIO_WEB_OUT=$(abspath $(BUILD))/web > /dev/null

# A self-contained folder any static server can host: index.html, shell.js, phstudio.js/.wasm/.data.
web: deps $(WEB_BUILD)/CMakeCache.txt
	$(EMENV) cmake --build $(WEB_BUILD) --target phstudio_web -j $(JOBS)
	@ls -l $(BUILD)/web | awk 'NR > 1 { printf "  %-14s %9d bytes\n", $$9, $$5 }'

# playwright-core for the browser tests, exactly as web/package-lock.json pins it (it drives Debian's
# Chromium; it never downloads a browser).
web/node_modules/.package-lock.json: web/package-lock.json | deps
	cd web && npm ci --no-audit --no-fund --loglevel=error
web-test-deps: web/node_modules/.package-lock.json

serve-web: web
	node web/serve.mjs $(BUILD)/web $${PORT:-8080}

# The core benchmarks natively and in WebAssembly under node, one after the other, and their ratios.
bench-web: build web
	$(EMENV) cmake --build $(WEB_BUILD) --target phstudio_bench -j $(JOBS)
	node web/bench-compare.mjs $(BUILD)/phstudio_bench $(WEB_BUILD)/phstudio_bench.js

# The studio on the default preset; without a display (no DISPLAY, no WAYLAND_DISPLAY) the main job
# headless (EGL): the scene played to its verdict, its picture and its video in $(BUILD)/run/ (default.png,
# default.mp4), and on stdout where they are and the verdict with its numbers (docs/studio.md).
run: build
	$(BUILD)/phstudio --out-dir $(BUILD)/run

bench: build
	$(BUILD)/phstudio_bench --benchmark_repetitions=9 --benchmark_report_aggregates_only=true

clean:
	rm -rf $(BUILD)

# Rewrites the measured figures between <!-- figures:NAME --> markers in docs/*.md from the built
# phstudio (tools/figures.py); ctest's docs_figures_current fails while one is stale. Review and commit.
figures: build
	python3 tools/figures.py --phstudio $(BUILD)/phstudio

# Regenerates the golden images of the rendering tests (tests/golden/cases.txt) deliberately: review the
# new pictures before committing them.
update-golden: build
	@grep -v '^#' tests/golden/cases.txt | while read name scene view steps; do \
	  env -u DISPLAY $(BUILD)/phstudio render assets/scenes/$$scene.json --out tests/golden/$$name.png \
	    --size 320x240 --steps $$steps --view $$view --panels off > /dev/null || exit 1; \
	  echo "tests/golden/$$name.png"; \
	done

# libFuzzer on the packet decoders and the scene parser (clang 14, address and undefined-behaviour
# sanitizers), FUZZ_SECONDS each (default 60), from tests/fuzz/seeds/. A crash is written to
# tests/fuzz/regressions/TARGET-crash-*: commit it, and ctest (FuzzRegressions) replays it for ever.
FUZZ_SECONDS ?= 60
fuzz: deps
	cmake -S . -B $(BUILD)/fuzz -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPHSTUDIO_FUZZ=ON > /dev/null
	cmake --build $(BUILD)/fuzz -j $(JOBS)
	@for t in command telemetry scene; do \
	  mkdir -p $(BUILD)/fuzz/corpus-$$t; \
	  echo "fuzz_$$t: $(FUZZ_SECONDS) s"; \
	  $(BUILD)/fuzz/tests/fuzz/fuzz_$$t -max_total_time=$(FUZZ_SECONDS) -max_len=4096 -print_final_stats=1 \
	    -artifact_prefix=tests/fuzz/regressions/$$t- $(BUILD)/fuzz/corpus-$$t tests/fuzz/seeds/$$t 2>&1 | grep -E "^(#[0-9]|stat::number_of_executed_units|==|SUMMARY|artifact)" | tail -4; \
	  test $${PIPESTATUS[0]} -eq 0 || exit 1; \
	done
