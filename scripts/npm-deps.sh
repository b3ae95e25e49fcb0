#!/usr/bin/env bash
# Installs the npm packages of one of the project's JavaScript folders into FOLDER/node_modules
# with `npm ci`, only when they are missing or FOLDER/package-lock.json changed since the last
# install (a stamp of its checksum). Without npm it says so and returns success: what needs
# the packages then says which to install, and its tests skip.
#
#   scripts/npm-deps.sh viewer     three and playwright-core, for the browser viewer and its test
#   scripts/npm-deps.sh facemesh   @mediapipe/face_mesh, for video import
set -euo pipefail
name="${1:?usage: npm-deps.sh viewer|facemesh}"
dir="$(cd "$(dirname "$0")/.." && pwd)/$name"
[ -f "$dir/package-lock.json" ] || { echo "npm-deps: no $dir/package-lock.json" >&2; exit 1; }
stamp="$dir/node_modules/.headmotion-lock.sha256"
if ! command -v npm >/dev/null 2>&1; then
  echo "$name-deps: npm not found, what needs $name/node_modules is unavailable and its tests skip"
  exit 0
fi
want="$(sha256sum "$dir/package-lock.json" | cut -d' ' -f1)"
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then
  echo "$name-deps: $name/node_modules up to date"
  exit 0
fi
echo "$name-deps: npm ci --prefix $name"
npm ci --prefix "$dir" --no-audit --no-fund
echo "$want" >"$stamp"
