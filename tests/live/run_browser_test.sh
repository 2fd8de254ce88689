#!/usr/bin/env bash
# End-to-end browser test of the live view (registered in tests/live/tests.cmake).
# usage: run_browser_test.sh [--shot NAME] [--final-stat KEY] ARTIFACT_DIR SERVER_COMMAND...
# (options as browser_test.mjs)
# Needs Debian's chromium (tools/install-deps.sh installs it; exits 77 = skipped when it is absent)
# and Node.js; installs playwright-core from the committed package-lock.json into
# tests/live/node_modules on first use.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
chromium="${HM_CHROMIUM:-/usr/bin/chromium}"
if [ ! -x "$chromium" ]; then
  echo "SKIP: $chromium is not installed (tools/install-deps.sh installs Debian's chromium)"
  exit 77
fi
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  echo "FAIL: node and npm are needed for the browser test (playwright-core)" >&2
  exit 1
fi
if [ ! -f "$here/node_modules/playwright-core/package.json" ]; then
  # one install at a time when several builds run their tests together
  flock "$here/package.json" bash -c \
    "cd '$here' && { [ -f node_modules/playwright-core/package.json ] || npm ci --no-audit --no-fund --loglevel=error; }"
fi
export HM_CHROMIUM="$chromium"
exec node "$here/browser_test.mjs" "$@"
