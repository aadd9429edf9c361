#!/usr/bin/env bash
# Quick start, second command: set up (with the browser test's Chromium and npm packages),
# build, and run the whole test suite with ctest. Tests that need ../shared/data skip with
# a message when it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --with-browser
exec ctest --test-dir build --output-on-failure -j "$(nproc)" "$@"
