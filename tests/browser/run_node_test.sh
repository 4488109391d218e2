#!/bin/sh
# Runs one browser test (a node script of this folder) when its tools are there; exit 77 (CTest's
# skip) with a message naming the missing one otherwise. Both come from scripts/bootstrap --with
# browser: Debian's chromium and node, and playwright-core in this folder's node_modules.
#   run_node_test.sh SCRIPT.js FFMPC SOURCE_DIR WORK_DIR
set -eu
here=$(cd "$(dirname "$0")" && pwd)
skip() { echo "skipped: $* (scripts/bootstrap --with browser installs it)"; exit 77; }
chromium=${FFMPC_CHROMIUM:-/usr/bin/chromium}
[ -x "$chromium" ] || skip "no browser at $chromium"
command -v node >/dev/null 2>&1 || skip "node is missing"
[ -f "$here/node_modules/playwright-core/package.json" ] ||
  skip "playwright-core is not installed in $here/node_modules"
script=$1
shift
exec node "$here/$script" "$@"
