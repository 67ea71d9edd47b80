#!/usr/bin/env bash
# Installs every Debian 12 package Artimate needs to build, test and benchmark.
# Non-interactive and idempotent; run as root (or through sudo) on a fresh machine.
set -euo pipefail

if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then exec sudo -E bash "$0" "$@"; fi
  echo "setup.sh: must run as root (or with sudo available)" >&2
  exit 1
fi

export DEBIAN_FRONTEND=noninteractive

packages=(
  # toolchain and test frameworks
  build-essential cmake pkg-config git clang libclang-rt-14-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  # geometry and numerics
  libeigen3-dev libcgal-dev libgmp-dev libmpfr-dev libtet1.5-dev tetgen libopenmesh-dev libtbb-dev
  libsuitesparse-dev libopenblas0-pthread # physics/: CHOLMOD through Eigen's CholmodSupport, threaded BLAS
  # VTK 9.1 (needs MPI headers for its VTK::mpi target on Debian 12)
  libvtk9-dev mpi-default-dev
  # formats and configuration
  libgraphviz-dev graphviz libtinyxml2-dev libtinygltf-dev nlohmann-json3-dev
  libtomlplusplus-dev libcli11-dev libfmt-dev libsndfile1-dev zlib1g-dev
  # speech
  espeak-ng libespeak-ng-dev
  # offscreen rendering and tools used by tests
  xvfb xauth libgl1-mesa-dri blender assimp-utils libxml2-utils opencollada-tools sox
  python3-dolfinx # tests/physics/fenics: independent FEniCSx check of the FEM reference
  python3-numpy # Blender's bundled glTF importer needs it (tests/export blender tests)
  # Python module (python/), MVIEW .mat corpora, corpus workflow (workflow/)
  pybind11-dev python3-dev python3-pytest python3-pandas python3-scipy libmatio-dev snakemake
  # the web viewer's browser tests (tests/web: headless Chromium, WebGL through SwiftShader)
  chromium
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
# Node.js is used only by the glTF validator test; keep an existing install (e.g. NodeSource).
command -v node >/dev/null 2>&1 || missing+=(nodejs)
command -v npm >/dev/null 2>&1 || missing+=(npm)

if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup.sh: installing ${missing[*]}" >&2
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup.sh: all Debian packages present" >&2
fi

# Khronos glTF validator for the export tests, installed into the repository's tools folder.
here="$(cd "$(dirname "$0")/.." && pwd)"
if [ ! -d "$here/tools/node_modules/gltf-validator" ] && [ -f "$here/tools/package.json" ]; then
  (cd "$here/tools" && npm install --no-audit --no-fund --silent) || {
    echo "setup.sh: npm install of the glTF validator failed" >&2; exit 1; }
fi

# The web viewer (web/): three.js and esbuild, pinned by web/package-lock.json, bundled into the
# `artimate` binary at build time; puppeteer-core drives the system Chromium in tests/web.
if [ -f "$here/web/package-lock.json" ] && { [ ! -x "$here/web/node_modules/.bin/esbuild" ] || [ ! -d "$here/web/node_modules/puppeteer-core" ]; }; then
  (cd "$here/web" && npm ci --no-audit --no-fund --silent) || {
    echo "setup.sh: npm ci in web/ failed" >&2; exit 1; }
fi
