#!/usr/bin/env bash
# Installs the video importer's npm packages (@mediapipe/face_mesh, playwright-core) into
# facemesh/node_modules with `npm ci`, only when they are missing or package-lock.json changed
# since the last install. Without npm it says so and returns success: importing a video then
# fails with a line naming what to install, and the tests that need the tracker skip.
set -euo pipefail
dir="$(cd "$(dirname "$0")/.." && pwd)/facemesh"
stamp="$dir/node_modules/.headmotion-lock.sha256"
if ! command -v npm >/dev/null 2>&1; then
  echo "facemesh-deps: npm not found, video import and its tests will be unavailable"
  exit 0
fi
want="$(sha256sum "$dir/package-lock.json" | cut -d' ' -f1)"
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then
  echo "facemesh-deps: facemesh/node_modules up to date"
  exit 0
fi
echo "facemesh-deps: npm ci --prefix facemesh"
npm ci --prefix "$dir" --no-audit --no-fund
echo "$want" >"$stamp"
