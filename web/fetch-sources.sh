#!/usr/bin/env bash
# The sources the browser build compiles with em++, from Debian's source packages (the binary
# packages hold native code only): Dear ImGui 1.86 (imgui) and Google Benchmark 1.7.1 (benchmark),
# the same releases as the desktop build's libimgui-dev and libbenchmark-dev.
# Usage: web/fetch-sources.sh DEST  -> DEST/imgui-1.86/, DEST/benchmark-1.7.1/
# apt-get source needs a deb-src entry: if none serves bookworm main, one is added (root or sudo) as
# /etc/apt/sources.list.d/phstudio-deb-src.sources. Its mirror and keyring are the machine's own: they are
# read from the apt entry (deb822 .sources or a sources.list line) that already serves bookworm main, so
# no mirror is named here.
#        web/fetch-sources.sh --print-entry  -> the "URIS|SIGNED-BY" the deb-src entry would get (tested)
set -euo pipefail
etc=${PHSTUDIO_APT_ETC:-/etc/apt}  # another folder only in the tests (tests/test_fetch_sources.sh)
dest=$1

# The URIs and keyring of the first binary entry serving bookworm main: prints "URIS|SIGNED-BY".
bookworm_main_entry() {
  local f
  for f in "$etc"/sources.list.d/*.sources; do
    [ -f "$f" ] || continue
    # deb822: stanzas separated by blank lines; comments ignored; field names are case-insensitive
    awk 'function flush() {
           if (types ~ /(^| )deb( |$)/ && suites ~ /(^| )bookworm( |$)/ && comps ~ /(^| )main( |$)/ && uris != "" && enabled !~ /^no$/) {
             print uris "|" signed; found = 1; exit
           }
           types = suites = comps = uris = signed = enabled = ""
         }
         /^[ \t]*#/ { next }
         /^[ \t]+[^ \t]/ { next }  # a continuation line (an inline key block)
         /^[ \t]*$/ { flush(); next }
         { key = tolower($1); sub(/:$/, "", key); $1 = ""; sub(/^[ \t]+/, "")
           if (key == "types") types = $0; else if (key == "suites") suites = $0; else if (key == "components") comps = $0
           else if (key == "uris") uris = $0; else if (key == "signed-by") signed = $0; else if (key == "enabled") enabled = tolower($0) }
         END { if (!found) flush() }' "$f" | head -n 1 | grep . && return 0
  done
  for f in "$etc/sources.list" "$etc"/sources.list.d/*.list; do
    [ -f "$f" ] || continue
    # one-line form: deb [options] URI SUITE COMPONENT...
    awk '$1 == "deb" {
           signed = ""; i = 2
           if ($2 ~ /^\[/) { while (i <= NF) { if ($i ~ /^signed-by=/) { signed = $i; sub(/^signed-by=/, "", signed); sub(/\]$/, "", signed) }
                                              if ($i ~ /\]$/) { i++; break } ; i++ } }
           uri = $i; suite = $(i + 1); main = 0
           for (j = i + 2; j <= NF; j++) if ($j == "main") main = 1
           if (suite == "bookworm" && main) { print uri "|" signed; exit }
         }' "$f" | head -n 1 | grep . && return 0
  done
  return 1
}

if [ "$dest" = --print-entry ]; then bookworm_main_entry; exit; fi
if [ -f "$dest/imgui-1.86/imgui.cpp" ] && [ -f "$dest/benchmark-1.7.1/src/benchmark.cc" ]; then exit 0; fi
mkdir -p "$dest"
sudo=""; [ "$(id -u)" = 0 ] || sudo=sudo
if ! (cd "$dest" && apt-get source --download-only imgui=1.86+ds-1 benchmark=1.7.1-1 >/dev/null 2>&1); then
  if ! grep -rqs '^Types:.*deb-src\|^deb-src ' "$etc/sources.list" "$etc/sources.list.d/"; then
    entry=$(bookworm_main_entry) || {
      echo "web/fetch-sources.sh: no apt entry serves bookworm main (in /etc/apt/sources.list or /etc/apt/sources.list.d/), so no deb-src entry can be derived; add one for bookworm main" >&2
      exit 1
    }
    uris=${entry%%|*}; signed=${entry#*|}
    case $signed in /*) ;; *) signed=/usr/share/keyrings/debian-archive-keyring.gpg ;; esac  # none, or an inline key
    echo "Adding a deb-src entry for bookworm main on this machine's own Debian mirror (/etc/apt/sources.list.d/phstudio-deb-src.sources)"
    printf 'Types: deb-src\nURIs: %s\nSuites: bookworm\nComponents: main\nSigned-By: %s\n' "$uris" "$signed" |
      $sudo tee "$etc/sources.list.d/phstudio-deb-src.sources" >/dev/null
  fi
  $sudo apt-get update -q >/dev/null
  (cd "$dest" && apt-get source -q --download-only imgui=1.86+ds-1 benchmark=1.7.1-1 2>&1 | grep -v "^NOTICE\|salsa\|^Please use\|^git clone\|to retrieve" || true)
fi
tar -xf "$dest/imgui_1.86+ds.orig.tar.xz" -C "$dest"
tar -xf "$dest/benchmark_1.7.1.orig.tar.gz" -C "$dest"
test -f "$dest/imgui-1.86/imgui.cpp" && test -f "$dest/benchmark-1.7.1/src/benchmark.cc"
