#!/usr/bin/env bash
# The sources the browser build compiles with em++, from Debian's source packages (the binary
# packages hold native code only): Dear ImGui 1.86 (imgui) and Google Benchmark 1.7.1 (benchmark),
# the same releases as the desktop build's libimgui-dev and libbenchmark-dev.
# Usage: web/fetch-sources.sh DEST  -> DEST/imgui-1.86/, DEST/benchmark-1.7.1/
# apt-get source needs a deb-src entry: if none serves bookworm main, one is added (root or sudo) as
# /etc/apt/sources.list.d/phstudio-deb-src.sources, on the same mirror and keyring as Debian's own.
set -euo pipefail
dest=$1
if [ -f "$dest/imgui-1.86/imgui.cpp" ] && [ -f "$dest/benchmark-1.7.1/src/benchmark.cc" ]; then exit 0; fi
mkdir -p "$dest"
sudo=""; [ "$(id -u)" = 0 ] || sudo=sudo
if ! (cd "$dest" && apt-get source --download-only imgui=1.86+ds-1 benchmark=1.7.1-1 >/dev/null 2>&1); then
  if ! grep -rqs '^Types:.*deb-src\|^deb-src ' /etc/apt/sources.list /etc/apt/sources.list.d/; then
    echo "Adding a deb-src entry for bookworm main (/etc/apt/sources.list.d/phstudio-deb-src.sources)"
    printf 'Types: deb-src\nURIs: http://deb.debian.org/debian\nSuites: bookworm\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' |
      $sudo tee /etc/apt/sources.list.d/phstudio-deb-src.sources >/dev/null
  fi
  $sudo apt-get update -q >/dev/null
  (cd "$dest" && apt-get source -q --download-only imgui=1.86+ds-1 benchmark=1.7.1-1 2>&1 | grep -v "^NOTICE\|salsa\|^Please use\|^git clone\|to retrieve" || true)
fi
tar -xf "$dest/imgui_1.86+ds.orig.tar.xz" -C "$dest"
tar -xf "$dest/benchmark_1.7.1.orig.tar.gz" -C "$dest"
test -f "$dest/imgui-1.86/imgui.cpp" && test -f "$dest/benchmark-1.7.1/src/benchmark.cc"
