#!/usr/bin/env bash
# Installs the Debian packages the build needs (only those missing, apt only when needed),
# then configures and builds into build/. Used by scripts/start.sh, scripts/test.sh and CI.
#   scripts/setup.sh [--with-browser]   (the browser test also needs Chromium and the npm
#                                        packages of tests/browser)
set -euo pipefail
cd "$(dirname "$0")/.."

with_browser=0
[ "${1:-}" = "--with-browser" ] && with_browser=1

# One list, kept in step with the find_package / pkg_check_modules calls in CMakeLists.txt.
packages=(
  cmake ninja-build g++ pkg-config
  libeigen3-dev nlohmann-json3-dev
  libsnappy-dev libzstd-dev
  libtorch-dev libopenblas0-openmp libgloo-dev
  libosmesa6-dev libpng-dev
  libcpp-httplib-dev
  libpugixml-dev libgeographiclib-dev libfreetype-dev fonts-dejavu-core libcli11-dev
  libgtest-dev libbenchmark-dev
)
[ $with_browser -eq 1 ] && packages+=(chromium nodejs npm)

bash scripts/install_packages.sh "${packages[@]}"

if [ $with_browser -eq 1 ]; then
  # playwright-core drives Debian's Chromium; it downloads no browser of its own.
  lock=tests/browser/package-lock.json
  stamp=tests/browser/node_modules/.installed-lock
  if [ ! -f "$stamp" ] || ! cmp -s "$lock" "$stamp"; then
    echo "setup: npm ci in tests/browser" >&2
    (cd tests/browser && npm ci --no-audit --no-fund --loglevel=error) >&2
    cp "$lock" "$stamp"
  fi
fi

build_type="${PRIME_BUILD_TYPE:-Release}"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE="$build_type" ${PRIME_CMAKE_ARGS:-} >&2
cmake --build build -j "$(nproc)" >&2
echo "setup: built build/bin/prime ($build_type)" >&2
