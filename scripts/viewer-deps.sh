#!/usr/bin/env bash
# Installs the browser viewer's npm packages (three, playwright-core) into viewer/node_modules
# with `npm ci`, only when they are missing or package-lock.json changed since the last install.
# Without npm it says so and returns success: the viewer test then skips.
set -euo pipefail
viewer="$(cd "$(dirname "$0")/.." && pwd)/viewer"
stamp="$viewer/node_modules/.headmotion-lock.sha256"
if ! command -v npm >/dev/null 2>&1; then
  echo "viewer-deps: npm not found, the viewer test will be skipped"
  exit 0
fi
want="$(sha256sum "$viewer/package-lock.json" | cut -d' ' -f1)"
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then
  echo "viewer-deps: viewer/node_modules up to date"
  exit 0
fi
echo "viewer-deps: npm ci --prefix viewer"
npm ci --prefix "$viewer" --no-audit --no-fund
echo "$want" >"$stamp"
