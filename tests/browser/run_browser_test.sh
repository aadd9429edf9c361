#!/bin/sh
# ctest entry for the real-browser test: skips (exit 77) with a clear message when node,
# Chromium or the npm packages are missing, so machines without them still pass.
# usage: run_browser_test.sh PRIME_EXE SOURCE_DIR ARTIFACT_DIR [TEST_FILE]
# (TEST_FILE: a .mjs beside this script, default workbench_browser_test.mjs)
here=$(dirname "$0")
test_file=${4:-workbench_browser_test.mjs}
if ! command -v node >/dev/null 2>&1; then
  echo "SKIP: node not found (apt-get install nodejs npm)"
  exit 77
fi
if [ ! -x "${PRIME_CHROMIUM:-/usr/bin/chromium}" ]; then
  echo "SKIP: ${PRIME_CHROMIUM:-/usr/bin/chromium} not found (apt-get install chromium)"
  exit 77
fi
if [ ! -d "$here/node_modules/playwright-core" ]; then
  echo "SKIP: playwright-core not installed (cd tests/browser && npm ci)"
  exit 77
fi
exec node "$here/$test_file" "$1" "$2" "$3"
