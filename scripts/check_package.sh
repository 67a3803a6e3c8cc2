#!/usr/bin/env bash
# Checks a Debian package of sfsreport (cpack -G DEB): that its Depends name the Debian
# package of every shared library the binary links, and the fonts it draws with, each one a
# package apt knows (so `apt install ./sfsreport_*.deb` pulls them in); that it holds the
# binary, the bundled data and the man page; and that the binary, unpacked anywhere, finds
# its data and lists the bundled presets.
# Usage: scripts/check_package.sh PACKAGE.deb [SOURCE_DIR]   (SOURCE_DIR: default, this checkout)
set -euo pipefail
deb=${1:?usage: check_package.sh PACKAGE.deb [SOURCE_DIR]}
src=${2:-$(cd "$(dirname "$0")/.." && pwd)}
[ -f "$deb" ] || { echo "check_package: $deb is not a file" >&2; exit 2; }
fail() { echo "check_package: $deb: $*" >&2; exit 1; }

depends=$(dpkg-deb -f "$deb" Depends)
[ -n "$depends" ] || fail "declares no Depends"
# Package names alone, without version constraints or alternatives' bars.
names=$(echo "$depends" | tr ',|' '\n\n' | sed -e 's/(.*)//' -e 's/ //g' | grep -v '^$' | sort -u)

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
dpkg-deb -x "$deb" "$tmp/root"
bin="$tmp/root/usr/bin/sfsreport"
[ -x "$bin" ] || fail "holds no executable usr/bin/sfsreport"

# Every library the binary links directly comes from a package it depends on.
for lib in $(objdump -p "$bin" | awk '$1 == "NEEDED" {print $2}'); do
  path=$(ldconfig -p | awk -v l="$lib" '$1 == l && !found {print $NF; found = 1}')
  [ -n "$path" ] || fail "links $lib, which this machine cannot resolve"
  # As ldconfig names it, else its target (merged /usr: dpkg knows one of the two paths).
  owner=$(dpkg -S "$path" 2>/dev/null | awk -F: 'NR == 1 {print $1}') || true
  [ -n "$owner" ] || owner=$(dpkg -S "$(readlink -f "$path")" 2>/dev/null | awk -F: 'NR == 1 {print $1}') || true
  [ -n "$owner" ] || fail "links $lib ($path), which no Debian package owns"
  grep -qx -- "$owner" <<<"$names" || fail "links $lib from package $owner, which Depends does not name: $depends"
done
grep -qx fonts-dejavu-core <<<"$names" || fail "Depends does not name fonts-dejavu-core (the figures' fonts)"
for n in $names; do
  apt-cache show --no-all-versions "$n" >/dev/null 2>&1 || fail "depends on $n, a package apt does not know"
done

# The data and the man page.
share="$tmp/root/usr/share/sfsreport"
for f in "$src"/presets/*.json; do [ -f "$share/presets/$(basename "$f")" ] || fail "lacks presets/$(basename "$f")"; done
for f in "$src"/report/schema/*.schema.json; do [ -f "$share/schema/$(basename "$f")" ] || fail "lacks schema/$(basename "$f")"; done
for f in "$src"/templates/*; do [ -f "$share/templates/$(basename "$f")" ] || fail "lacks templates/$(basename "$f")"; done
for f in README.md docs/design.md docs/validation.md bench/README.md; do [ -f "$share/$f" ] || fail "lacks $f"; done
[ -x "$share/scripts/validate_json.py" ] || fail "lacks an executable scripts/validate_json.py"
man="$tmp/root/usr/share/man/man1/sfsreport.1.gz"
[ -f "$man" ] || fail "lacks usr/share/man/man1/sfsreport.1.gz"
man_text=$(zcat "$man")  # whole, so that no early-exiting grep leaves zcat a broken pipe
for word in '^\.TH SFSREPORT' '^\.SH DESCRIPTION' 'lammps' 'presets' '\\-\\-realisations' '^\.SH FILES'; do
  grep -q -- "$word" <<<"$man_text" || fail "man page lacks $word"
done

# Unpacked elsewhere, the binary finds its own data.
listed=$(cd "$tmp" && env -u SFS_PRESETS_DIR "$bin" presets list | cut -f1 | sort | tr '\n' ' ')
expected=$(for f in "$src"/presets/*.json; do basename "$f" .json; done | sort | tr '\n' ' ')
[ "$listed" = "$expected" ] || fail "the unpacked binary lists presets '$listed', not '$expected'"
echo "check_package: $deb: $(echo "$names" | wc -l) dependencies ($(echo "$names" | tr '\n' ' ')), binary, data and man page"
