#!/usr/bin/env bash
# web/fetch-sources.sh derives its deb-src entry from the machine's own apt entry for bookworm main
# (issue 17: no mirror is written into the repository). Each case is an apt folder of its own; the
# expected line is the URIs and keyring of the one entry that serves bookworm main.
set -u
script=$(dirname "$0")/../../web/fetch-sources.sh
root=$(mktemp -d); trap 'rm -rf "$root"' EXIT
failed=0; passed=0
check() {  # NAME EXPECTED (an empty one: no entry, exit 1)
  local out rc
  out=$(PHSTUDIO_APT_ETC="$root/$1" bash "$script" --print-entry 2>/dev/null); rc=$?
  if [ -z "$2" ] && [ $rc -ne 0 ] && [ -z "$out" ]; then passed=$((passed + 1)); return; fi
  if [ -n "$2" ] && [ $rc -eq 0 ] && [ "$out" = "$2" ]; then passed=$((passed + 1)); return; fi
  echo "FAIL $1: got '$out' (exit $rc), expected '${2:-nothing, exit 1}'"; failed=$((failed + 1))
}
case_dir() { mkdir -p "$root/$1/sources.list.d"; echo "$root/$1"; }

# deb822, as Debian 12 installs it: the security stanza first must not be taken, comments skipped
d=$(case_dir deb822)
cat > "$d/sources.list.d/debian.sources" <<'X'
Types: deb
# http://old.example/archive
URIs: http://security.example/debian-security
Suites: bookworm-security
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg

Types: deb
URIs: http://mirror.example/debian
Suites: bookworm bookworm-updates
Components: main contrib
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
X
check deb822 "http://mirror.example/debian|/usr/share/keyrings/debian-archive-keyring.gpg"

# deb822: a disabled stanza, lower-case field names, no trailing blank line, two URIs
d=$(case_dir deb822-disabled)
printf 'Types: deb\nURIs: http://off.example/debian\nSuites: bookworm\nComponents: main\nEnabled: no\n\ntypes: deb deb-src\nuris: http://a.example/debian http://b.example/debian\nsuites: bookworm\ncomponents: main\nsigned-by: /etc/keys/k.gpg' > "$d/sources.list.d/x.sources"
check deb822-disabled "http://a.example/debian http://b.example/debian|/etc/keys/k.gpg"

# deb822 serving only another suite: no entry; a sources.list line then serves bookworm main
d=$(case_dir list)
printf 'Types: deb\nURIs: http://other.example/debian\nSuites: trixie\nComponents: main\n' > "$d/sources.list.d/t.sources"
printf '# deb http://commented.example/debian bookworm main\ndeb http://sec.example/debian-security bookworm-security main\ndeb [arch=amd64 signed-by=/k/d.gpg] http://list.example/debian bookworm main non-free\n' > "$d/sources.list"
check list "http://list.example/debian|/k/d.gpg"

# a plain sources.list line without options
d=$(case_dir list-plain)
printf 'deb http://plain.example/debian bookworm contrib main\n' > "$d/sources.list"
check list-plain "http://plain.example/debian|"

# an inline key block (continuation lines) is not read as fields
d=$(case_dir inline-key)
printf 'Types: deb\nURIs: http://inline.example/debian\nSuites: bookworm\nComponents: main\nSigned-By:\n -----BEGIN PGP PUBLIC KEY BLOCK-----\n URIs: http://wrong.example/\n .\n -----END PGP PUBLIC KEY BLOCK-----\n' > "$d/sources.list.d/i.sources"
check inline-key "http://inline.example/debian|"

# nothing serves bookworm main: no entry, and a non-zero exit
d=$(case_dir none)
printf 'deb http://x.example/debian bookworm contrib\n' > "$d/sources.list"
check none ""

echo "$passed passed, $failed failed"
[ $failed -eq 0 ]
