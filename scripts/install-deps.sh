#!/usr/bin/env bash
# The one list of Debian 12 packages sfsreport needs, installed only where missing.
# Idempotent: a second run installs nothing. Needs root (or sudo) and apt.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config git
  # numerics and I/O
  libeigen3-dev libhdf5-dev nlohmann-json3-dev libssl-dev zlib1g-dev
  # command line, templates, and the schema check of what the tool reads back (header-only)
  libcli11-dev libkainjow-mustache-dev libvalijson-dev
  # rendering: VTK 9.1 (GLX build) driven off-screen through OSMesa
  libvtk9-dev libosmesa6-dev fonts-dejavu-core
  # the rendering fallback where no OSMesa context can be made
  xvfb xauth
  # the man page (from the command line's help) and the Debian package (cpack -G DEB reads
  # the binary's libraries with dpkg-shlibdeps, from dpkg-dev, and file)
  help2man dpkg-dev file
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # cross-checks and scale-out: LAMMPS (GRANULAR package) with OpenMPI
  lammps openmpi-bin
  # python used by a few test helpers (Debian's interpreter, not the PATH one);
  # python3-jsonschema validates report.json against report/schema/ independently of our code
  python3-h5py python3-numpy python3-jsonschema
  # the report test opens index.html in headless Chromium
  chromium
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
