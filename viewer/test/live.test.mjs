// End-to-end test of the viewer's live mode in headless Chromium:
//
//   node viewer/test/live.test.mjs --cli build/release/apps/headmotion/headmotion --out DIR
//
// Writes a head track that sways in yaw and a silent WAV, runs `headmotion play --loop --audio
// WAV --send ws://127.0.0.1:PORT`, opens the viewer at ?live=ws://127.0.0.1:PORT and checks that
// the head follows the stream (the pose on screen is the track's at the pose time), that the
// delay is measured and that the audio served by play plays near the pose times; then stops
// play with SIGINT and checks its counts. Exits 77 (skip) when Chromium or the npm modules are
// missing.

import { spawn } from 'node:child_process';
import fs from 'node:fs';
import net from 'node:net';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

import { startServer } from '../serve.mjs';
import { argValue, check, failures, requireBrowser } from './harness.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const repoRoot = path.resolve(here, '..', '..');
const viewerDir = path.join(repoRoot, 'viewer');
const cli = path.resolve(argValue('--cli', path.join(repoRoot, 'build/release/apps/headmotion/headmotion')));
const outDir = path.resolve(argValue('--out', path.join(repoRoot, 'build/viewer-live-test')));
const chromiumPath = process.env.CHROMIUM || '/usr/bin/chromium';
const chromium = await requireBrowser({ viewerDir, chromiumPath, cli });

// A 4 s track at 30 fps: yaw = 25 sin(2 pi t / 2) degrees, nothing else.
const FPS = 30;
const FRAMES = 120;
const DURATION = FRAMES / FPS;
const yawAt = (t) => 25 * Math.sin(2 * Math.PI * t / 2);
fs.mkdirSync(outDir, { recursive: true });
const dataDir = fs.mkdtempSync(path.join(outDir, 'data-'));
const trackPath = path.join(dataDir, 'sway.csv');
const rows = ['time_s,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg'];
for (let i = 0; i < FRAMES; i += 1) {
  const t = i / FPS;
  const half = yawAt(t) * Math.PI / 360;
  rows.push(`${t},${Math.cos(half)},0,${Math.sin(half)},0,${yawAt(t)},0,0`);
}
fs.writeFileSync(trackPath, `${rows.join('\n')}\n`);

// A silent 16-bit mono WAV as long as the track.
const rate = 8000;
const samples = Math.round(rate * DURATION);
const wav = Buffer.alloc(44 + 2 * samples);
wav.write('RIFF', 0); wav.writeUInt32LE(36 + 2 * samples, 4); wav.write('WAVE', 8);
wav.write('fmt ', 12); wav.writeUInt32LE(16, 16); wav.writeUInt16LE(1, 20); wav.writeUInt16LE(1, 22);
wav.writeUInt32LE(rate, 24); wav.writeUInt32LE(2 * rate, 28); wav.writeUInt16LE(2, 32);
wav.writeUInt16LE(16, 34); wav.write('data', 36); wav.writeUInt32LE(2 * samples, 40);
const wavPath = path.join(dataDir, 'silence.wav');
fs.writeFileSync(wavPath, wav);

const port = await new Promise((resolve) => {
  const s = net.createServer();
  s.listen(0, '127.0.0.1', () => { const p = s.address().port; s.close(() => resolve(p)); });
});
const wsUrl = `ws://127.0.0.1:${port}`;
const play = spawn(cli, ['play', trackPath, '--loop', '--audio', wavPath, '--send', wsUrl],
                   { stdio: ['ignore', 'pipe', 'pipe'] });
let playErr = '';
play.stderr.on('data', (d) => { playErr += d; });
const exited = new Promise((resolve) => play.on('exit', (code, signal) => resolve({ code, signal })));
const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));
for (let i = 0; i < 100 && !playErr.includes('listening on'); i += 1) await sleep(50);
check(playErr.includes(`listening on ${wsUrl}`), `play did not start: ${playErr}`);

const { origin, server } = await startServer({ root: repoRoot });
const browser = await chromium.launch({
  executablePath: chromiumPath,
  args: ['--no-sandbox', '--autoplay-policy=no-user-gesture-required',
         '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
try {
  const page = await browser.newPage({ viewport: { width: 960, height: 540 } });
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.goto(`${origin}/viewer/index.html?live=${encodeURIComponent(wsUrl)}`);
  await page.waitForFunction(() => window.headmotionViewer?.live?.poses > 40, null, { timeout: 20000 });
  // The pose on screen is the track's pose at the pose's media time.
  let worst = 0;
  for (let k = 0; k < 10; k += 1) {
    const s = await page.evaluate(() => {
      const l = window.headmotionViewer.live;
      return { time: l.time, q: l.quaternion, delay: l.delayMs, audioTime: l.audioTime };
    });
    const t = s.time % DURATION;
    const expected = yawAt(Math.round(t * FPS) / FPS);
    const yaw = 2 * Math.atan2(s.q[1], s.q[3]) * 180 / Math.PI;
    worst = Math.max(worst, Math.abs(yaw - expected));
    check(Math.abs(s.q[0]) < 1e-9 && Math.abs(s.q[2]) < 1e-9, `yaw only: ${s.q}`);
    check(Number.isFinite(s.delay) && s.delay >= 0 && s.delay < 1000, `delay ${s.delay} ms`);
    await sleep(100);
  }
  check(worst < 1e-6, `head yaw differs from the track by ${worst} degrees`);
  const audio = await page.evaluate(() => ({
    url: window.headmotionViewer.live.audioUrl,
    audioTime: window.headmotionViewer.live.audioTime,
    time: window.headmotionViewer.live.time,
  }));
  check(audio.url === `http://127.0.0.1:${port}/audio`, `audio url ${audio.url}`);
  check(Math.abs(audio.audioTime - (audio.time % DURATION)) < 0.5 ||
        Math.abs(audio.audioTime - audio.time) < 0.5,
        `audio at ${audio.audioTime} s, poses at ${audio.time} s`);
  await page.screenshot({ path: path.join(outDir, 'live.png') });
  check(errors.length === 0, `page errors: ${errors.join('; ')}`);
} finally {
  await browser.close();
  server.close();
  play.kill('SIGINT');
}
const { code } = await exited;
check(code === 0, `play exit ${code}: ${playErr}`);
check(/clients 1/.test(playErr), `play counts: ${playErr}`);
console.log(failures() ? `${failures()} failure(s)` : 'viewer live mode: ok');
process.exit(failures() ? 1 : 0);
