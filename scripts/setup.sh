#!/usr/bin/env bash
# Installs the Debian packages the build needs (only those missing, apt only when needed),
# then configures and builds into build/. Used by scripts/start.sh, scripts/test.sh and CI.
set -euo pipefail
cd "$(dirname "$0")/.."

# One list, kept in step with the find_package calls in CMakeLists.txt (see README).
packages=(
  cmake ninja-build g++ pkg-config
  libeigen3-dev nlohmann-json3-dev
  libsnappy-dev libzstd-dev
  libopenblas0-openmp
  libosmesa6-dev libpng-dev
  libgtest-dev libbenchmark-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
else
  echo "setup: all Debian packages present" >&2
fi

build_type="${PRIME_BUILD_TYPE:-Release}"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE="$build_type" ${PRIME_CMAKE_ARGS:-} >&2
cmake --build build -j "$(nproc)" >&2
echo "setup: built build/bin/prime ($build_type)" >&2
