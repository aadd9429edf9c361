#!/usr/bin/env bash
# Quick start, first command: set up, build, and open the embedded sample scenes.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
exec build/bin/prime data ls --data samples "$@"
