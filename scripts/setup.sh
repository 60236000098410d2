#!/usr/bin/env bash
# Installs everything casevac needs on Debian/Ubuntu (run as root or with sudo available):
# Debian packages (chromium included, for the browser tests; clang-14 and libFuzzer for the fuzz
# targets; slurmctld, slurmd, slurm-client and munge for the single-node Slurm test), GLPK's C
# sources (for the WebAssembly build) and the npm packages of package-lock.json (uPlot for the
# page, playwright-core for the browser tests). Idempotent and quiet when everything is present.
# Used by run.sh and test.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -gt 0 ]; then
  echo "setup.sh: takes no options (got '$1')" >&2
  exit 2
fi

as_root() {
  if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi
}

packages=(cmake ninja-build g++ git python3 dpkg-dev
          libeigen3-dev libglpk-dev doctest-dev libcli11-dev nlohmann-json3-dev
          pybind11-dev python3-dev python3-numpy
          emscripten node-acorn node-typescript parallel chromium clang-14 libfuzzer-14-dev
          slurmctld slurmd slurm-client munge)
missing=()
for package in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" ||
    missing+=("$package")
done
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then missing+=(nodejs npm); fi
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  as_root apt-get update -qq
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null
fi

# GLPK 5.0's C sources from Debian's source package, compiled with emcc by our CMake.
glpk_dir=build/_deps/glpk-5.0
if [ ! -f "$glpk_dir/src/glpk.h" ]; then
  if ! grep -rqs "^Types:.*deb-src" /etc/apt/sources.list.d/ &&
     ! grep -qs "^deb-src" /etc/apt/sources.list; then
    echo "setup: adding a deb-src entry for Debian's source packages"
    suites=$(. /etc/os-release && echo "$VERSION_CODENAME")
    as_root tee /etc/apt/sources.list.d/casevac-deb-src.sources >/dev/null <<SOURCES
Types: deb-src
URIs: http://deb.debian.org/debian
Suites: $suites
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SOURCES
    as_root apt-get update -qq
  fi
  echo "setup: fetching GLPK's sources (apt-get source glpk)"
  work=$(mktemp -d)
  (cd "$work" && apt-get source -qq glpk >/dev/null 2>&1) ||
    { echo "setup: 'apt-get source glpk' failed" >&2; exit 1; }
  mkdir -p build/_deps
  rm -rf "$glpk_dir"
  mv "$work"/glpk-5.0 "$glpk_dir"
  rm -rf "$work"
fi

# npm packages (package-lock.json): uPlot for the page's charts, playwright-core for the browser
# tests. Reinstalled when node_modules is missing or was installed from another lock file.
stamp=node_modules/.casevac-package-lock.json
if ! cmp -s package-lock.json "$stamp"; then
  echo "setup: installing the npm packages (npm ci)"
  npm ci --no-audit --no-fund --loglevel=error >/dev/null
  cp package-lock.json "$stamp"
fi

# The presets build with Ninja; a build directory configured by an older checkout with Make would
# stop CMake with a generator mismatch, so its cache goes (the next build compiles afresh).
for cache in build/*/CMakeCache.txt; do
  if [ -f "$cache" ] && grep -q '^CMAKE_GENERATOR:INTERNAL=Unix Makefiles$' "$cache"; then
    echo "setup: $(dirname "$cache") was configured for Make; clearing it for Ninja"
    rm -rf "$cache" "$(dirname "$cache")/CMakeFiles"
  fi
done
