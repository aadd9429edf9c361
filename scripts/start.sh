#!/usr/bin/env bash
# Quick start, first command: set up, build, and serve the workbench on the embedded
# sample scenes at http://127.0.0.1:8080 (Ctrl-C stops it). Extra arguments go to
# `prime serve` (e.g. --data DIR --port 8081).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
exec build/bin/prime serve --data samples "$@"
