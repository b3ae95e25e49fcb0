// What the viewer's browser tests share: skipping (CTest's SKIP_RETURN_CODE 77), counting failed
// checks, and the prerequisites (Chromium, the npm modules, the headmotion CLI).
import fs from 'node:fs';
import path from 'node:path';

export const SKIP = 77;

export function skip(reason) {
  console.log(`SKIP: ${reason}`);
  process.exit(SKIP);
}

let failed = 0;
export function check(condition, message) {
  if (condition) return;
  failed += 1;
  console.error(`FAIL: ${message}`);
}
export const failures = () => failed;

export function argValue(name, fallback) {
  const i = process.argv.indexOf(name);
  return i >= 0 && i + 1 < process.argv.length ? process.argv[i + 1] : fallback;
}

// Skips without Chromium or the npm modules, fails without the CLI; returns playwright's chromium.
export async function requireBrowser({ viewerDir, chromiumPath, cli, extra = () => {} }) {
  if (!fs.existsSync(chromiumPath)) skip(`${chromiumPath} not found (apt-get install chromium)`);
  for (const module of ['three', 'playwright-core']) {
    if (!fs.existsSync(path.join(viewerDir, 'node_modules', module, 'package.json'))) {
      skip(`viewer/node_modules/${module} missing (npm ci --prefix viewer)`);
    }
  }
  extra();
  if (!fs.existsSync(cli)) {
    console.error(`FAIL: headmotion CLI not found at ${cli}`);
    process.exit(1);
  }
  const playwright = path.join(viewerDir, 'node_modules', 'playwright-core', 'index.mjs');
  return (await import(playwright)).chromium;
}
