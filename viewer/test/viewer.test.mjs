// End-to-end test of the browser viewer in a real headless Chromium.
//
//   node viewer/test/viewer.test.mjs --cli build/release/apps/headmotion/headmotion --out DIR
//
// Synthesises head motion for a LibriVox recording to BVH, GLB and (as the reference) CSV,
// serves the repository and those files from a local HTTP server, opens the viewer on each
// motion file plus the audio, and checks that the head joint's rotation follows the file at
// seek times and during playback, driven by the audio clock. Saves a screenshot per format
// into DIR. Exits 77 (CTest's SKIP_RETURN_CODE) when Chromium, the npm modules or the
// recording are missing.

import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

import { startServer } from '../serve.mjs';
import { argValue, check, failures, requireBrowser, skip } from './harness.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const repoRoot = path.resolve(here, '..', '..');
const viewerDir = path.join(repoRoot, 'viewer');

const cli = path.resolve(argValue('--cli', path.join(repoRoot, 'build/release/apps/headmotion/headmotion')));
const outDir = path.resolve(argValue('--out', path.join(repoRoot, 'build/viewer-test')));
const audioPath = argValue('--audio',
  '/usr/share/pocketsphinx/test/data/librivox/sense_and_sensibility_01_austen_64kb-0870.wav');
const chromiumPath = process.env.CHROMIUM || '/usr/bin/chromium';

// Rotations must match the file to this (degrees): the BVH keeps 6 decimals of a degree, the
// GLB 32-bit floats; the viewer interpolates between keys with slerp, the reference with
// linear interpolation of the quaternion, which differ by far less at 30 fps.
const SEEK_TOLERANCE_DEG = 0.01;
const PLAYBACK_TOLERANCE_DEG = 0.05;

// ---------------------------------------------------------------------------------------------
// Prerequisites.

const chromium = await requireBrowser({
  viewerDir, chromiumPath, cli,
  extra: () => {
    if (!fs.existsSync(audioPath)) skip(`${audioPath} not found (apt-get install pocketsphinx-testdata)`);
  },
});

// ---------------------------------------------------------------------------------------------
// Motion files and the reference rotation.

fs.mkdirSync(outDir, { recursive: true });
const dataDir = fs.mkdtempSync(path.join(outDir, 'data-'));

function synth(output) {
  const run = spawnSync(cli, ['synth', audioPath, '-o', output], { encoding: 'utf8' });
  if (run.status !== 0) {
    console.error(`FAIL: headmotion synth -o ${output}: exit ${run.status}\n${run.stderr}`);
    process.exit(1);
  }
}

const files = {
  bvh: path.join(dataDir, 'take.bvh'),
  glb: path.join(dataDir, 'take.glb'),
  csv: path.join(dataDir, 'take.csv'),
};
for (const file of Object.values(files)) synth(file);

function readCsv(file) {
  const lines = fs.readFileSync(file, 'utf8').trim().split('\n');
  const header = lines[0].split(',').map((s) => s.trim());
  const column = (name) => {
    const i = header.indexOf(name);
    if (i < 0) throw new Error(`${file}: no column ${name}`);
    return i;
  };
  const cols = ['time_s', 'qw', 'qx', 'qy', 'qz', 'yaw_deg', 'pitch_deg', 'roll_deg'].map(column);
  return lines.slice(1).map((line) => {
    const v = line.split(',').map(Number);
    const [t, w, x, y, z, yaw, pitch, roll] = cols.map((i) => v[i]);
    return { t, q: [x, y, z, w], yaw, pitch, roll };
  });
}

const reference = readCsv(files.csv);
const fps = (reference.length - 1) / (reference[reference.length - 1].t - reference[0].t);
const startTime = reference[0].t;
console.log(`reference: ${reference.length} frames at ${fps.toFixed(3)} fps, start ${startTime} s`);

const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
function angleDeg(a, b) {
  const d = Math.min(1, Math.abs(dot(a, b)) / Math.sqrt(dot(a, a) * dot(b, b)));
  return 2 * Math.acos(d) * 180 / Math.PI;
}

// The reference rotation at time t (on the motion file's timeline), normalised linear
// interpolation between neighbouring frames on one hemisphere.
function referenceAt(t) {
  const f = Math.max(0, Math.min((t - startTime) * fps, reference.length - 1));
  const i = Math.min(Math.floor(f), reference.length - 2);
  const u = f - i;
  const a = reference[i].q;
  let b = reference[i + 1].q;
  if (dot(a, b) < 0) b = b.map((c) => -c);
  const q = a.map((c, k) => c * (1 - u) + b[k] * u);
  const n = Math.sqrt(dot(q, q));
  return q.map((c) => c / n);
}

// Yaw, pitch, roll in degrees of R = Ry(yaw) Rx(pitch) Rz(roll), the CSV's convention.
function yawPitchRoll([x, y, z, w]) {
  const m13 = 2 * (x * z + w * y);
  const m23 = 2 * (y * z - w * x);
  const m33 = 1 - 2 * (x * x + y * y);
  const m21 = 2 * (x * y + w * z);
  const m22 = 1 - 2 * (x * x + z * z);
  const deg = 180 / Math.PI;
  return {
    yaw: Math.atan2(m13, m33) * deg,
    pitch: Math.asin(Math.max(-1, Math.min(1, -m23))) * deg,
    roll: Math.atan2(m21, m22) * deg,
  };
}

// The repository at /, the synthesised files at /data/, the audio at /audio.wav.
const { server, origin } = await startServer({
  root: repoRoot, mounts: { '/data/': dataDir, '/audio.wav': audioPath },
});

// ---------------------------------------------------------------------------------------------
// The browser.

const began = Date.now();
const browser = await chromium.launch({
  executablePath: chromiumPath,
  args: ['--no-sandbox', '--autoplay-policy=no-user-gesture-required',
         '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));
const screenshots = [];

async function checkFormat(kind, motionFile) {
  const label = kind.toUpperCase();
  const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
  const consoleErrors = [];
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  page.on('pageerror', (e) => consoleErrors.push(String(e)));
  page.on('response', (r) => { if (r.status() >= 400) consoleErrors.push(`${r.status()} ${r.url()}`); });

  const url = `${origin}/viewer/index.html?motion=/data/${path.basename(motionFile)}&audio=/audio.wav`;
  await page.goto(url);
  await page.waitForFunction(
    () => window.headmotionViewer && (window.headmotionViewer.error ||
          (window.headmotionViewer.ready && window.headmotionViewer.audioReady)),
    null, { timeout: 30000 });
  const info = await page.evaluate(() => {
    const v = window.headmotionViewer;
    return { error: v.error, format: v.format, frames: v.frames, fps: v.fps, duration: v.duration };
  });
  check(!info.error, `${label}: viewer error ${info.error}`);
  // Loaded from the link, the pickers still name the files.
  const names = await page.evaluate(() => [document.getElementById('motion-name').textContent,
                                           document.getElementById('audio-name').textContent]);
  check(names[0] === path.basename(motionFile) && names[1] === 'audio.wav',
        `${label}: the pickers show ${JSON.stringify(names)} after loading from the link`);
  check(info.frames === reference.length,
        `${label}: ${info.frames} frames in the viewer, ${reference.length} in the CSV`);
  check(Math.abs(info.fps - fps) < 1e-3, `${label}: ${info.fps} fps in the viewer, ${fps} in the CSV`);
  check(info.duration >= (reference.length - 1) / fps - 1e-3,
        `${label}: duration ${info.duration} s shorter than the motion`);

  // BVH has no start time: its first frame is at 0 on the audio clock, as in the viewer.
  const fileStart = kind === 'bvh' ? startTime : 0;

  // Seek to frames across the take and compare with the CSV.
  let worstSeek = 0;
  const n = reference.length;
  for (const i of [0, 1, Math.floor(n / 5), Math.floor(n / 2), Math.floor((4 * n) / 5), n - 1]) {
    const t = i / fps + (kind === 'bvh' ? 0 : startTime);
    const s = await page.evaluate((time) => {
      window.headmotionViewer.seek(time);
      return window.headmotionViewer.sample();
    }, t);
    const expected = referenceAt(s.time + fileStart);
    const error = angleDeg(s.quaternion, expected);
    worstSeek = Math.max(worstSeek, error);
    check(error < SEEK_TOLERANCE_DEG,
          `${label}: frame ${i} at ${s.time} s: ${error.toFixed(4)} deg from the file`);
    const got = yawPitchRoll(s.quaternion);
    const want = reference[i];
    for (const axis of ['yaw', 'pitch', 'roll']) {
      check(Math.abs(got[axis] - want[axis]) < SEEK_TOLERANCE_DEG,
            `${label}: frame ${i} ${axis} ${got[axis].toFixed(4)} deg, file ${want[axis]} deg`);
    }
  }

  // Play from 1 s for about 2.5 s, sampling the pose: it must move, follow the file at the
  // audio's time, and the clock must advance at the real rate.
  await page.evaluate(() => window.headmotionViewer.seek(1.0));
  const wallStart = Date.now();
  await page.evaluate(() => window.headmotionViewer.play());
  const samples = [];
  while (Date.now() - wallStart < 2500) {
    await sleep(100);
    samples.push(await page.evaluate(() => ({
      ...window.headmotionViewer.sample(),
      audioTime: document.getElementById('audio').currentTime,
      paused: document.getElementById('audio').paused,
    })));
  }
  const wallSeconds = (Date.now() - wallStart) / 1000;
  await page.evaluate(() => window.headmotionViewer.pause());
  const first = samples[0];
  const last = samples[samples.length - 1];
  const advanced = last.time - first.time;
  check(!last.paused, `${label}: the audio was not playing`);
  check(advanced > 0.5 * (wallSeconds - 0.2) && advanced < 1.5 * wallSeconds,
        `${label}: playback advanced ${advanced.toFixed(3)} s in ${wallSeconds.toFixed(3)} s`);
  let worstPlay = 0;
  let maxMove = 0;
  let expectedMove = 0;
  let distinct = 1;
  for (let k = 0; k < samples.length; ++k) {
    const s = samples[k];
    check(Math.abs(s.time - s.audioTime) < 0.1,
          `${label}: pose at ${s.time} s while the audio is at ${s.audioTime} s`);
    worstPlay = Math.max(worstPlay, angleDeg(s.quaternion, referenceAt(s.time + fileStart)));
    maxMove = Math.max(maxMove, angleDeg(s.quaternion, first.quaternion));
    expectedMove = Math.max(expectedMove, angleDeg(referenceAt(s.time + fileStart),
                                                   referenceAt(first.time + fileStart)));
    if (k > 0 && angleDeg(s.quaternion, samples[k - 1].quaternion) > 1e-4) distinct += 1;
  }
  check(worstPlay < PLAYBACK_TOLERANCE_DEG,
        `${label}: during playback the head is up to ${worstPlay.toFixed(4)} deg from the file`);
  // The file's own turn over the played span.
  const fileMove = Math.max(...reference
    .filter((r) => r.t - fileStart >= first.time && r.t - fileStart <= last.time)
    .map((r) => angleDeg(r.q, referenceAt(first.time + fileStart))));
  // The samples fall where the load lets them, so the turn is checked against the file at the
  // sampled times; the file's full turn over the span is reported.
  check(maxMove > 0.5 && Math.abs(maxMove - expectedMove) < PLAYBACK_TOLERANCE_DEG,
        `${label}: the head turned ${maxMove.toFixed(3)} deg during playback, the file ` +
        `${expectedMove.toFixed(3)} deg at the same times`);
  check(distinct >= samples.length / 2,
        `${label}: only ${distinct} distinct poses in ${samples.length} samples`);

  // Paused: the pose holds.
  const held = await page.evaluate(() => window.headmotionViewer.sample());
  await sleep(300);
  const still = await page.evaluate(() => window.headmotionViewer.sample());
  check(held.time === still.time && angleDeg(held.quaternion, still.quaternion) === 0,
        `${label}: the head moved while paused`);

  // A screenshot on the most turned frame of the take.
  let turned = 0;
  for (let i = 1; i < n; ++i) {
    if (angleDeg(reference[i].q, [0, 0, 0, 1]) > angleDeg(reference[turned].q, [0, 0, 0, 1])) turned = i;
  }
  await page.evaluate((time) => window.headmotionViewer.seek(time),
                      turned / fps + (kind === 'bvh' ? 0 : startTime));
  await page.evaluate(() => new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve))));
  const shot = path.join(outDir, `viewer-${kind}.png`);
  await page.screenshot({ path: shot });
  screenshots.push(shot);

  check(consoleErrors.length === 0, `${label}: console errors: ${consoleErrors.join(' | ')}`);
  console.log(`${label}: ${info.frames} frames; worst seek error ${worstSeek.toExponential(1)} deg, ` +
              `worst playback error ${worstPlay.toExponential(1)} deg over ${samples.length} samples, ` +
              `${advanced.toFixed(2)} s played in ${wallSeconds.toFixed(2)} s, head turned ` +
              `${maxMove.toFixed(2)} deg (file ${fileMove.toFixed(2)} deg)`);
  await page.close();
}

// The file pickers: the same BVH and audio chosen in the page instead of linked.
async function checkFilePickers() {
  const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
  await page.goto(`${origin}/viewer/index.html`);
  await page.setInputFiles('#motion-file', files.bvh);
  await page.setInputFiles('#audio-file', audioPath);
  await page.waitForFunction(
    () => window.headmotionViewer.error ||
          (window.headmotionViewer.ready && window.headmotionViewer.audioReady),
    null, { timeout: 30000 });
  const i = Math.floor(reference.length / 3);
  const s = await page.evaluate((time) => {
    const v = window.headmotionViewer;
    v.seek(time);
    return { error: v.error, frames: v.frames, duration: v.duration, ...v.sample() };
  }, i / fps);
  check(!s.error, `file pickers: viewer error ${s.error}`);
  check(s.frames === reference.length, `file pickers: ${s.frames} frames`);
  const names = await page.evaluate(() => [document.getElementById('motion-name').textContent,
                                           document.getElementById('audio-name').textContent]);
  check(names[0] === path.basename(files.bvh) && names[1] === path.basename(audioPath),
        `file pickers: they show ${JSON.stringify(names)}`);
  const error = angleDeg(s.quaternion, referenceAt(s.time + startTime));
  check(error < SEEK_TOLERANCE_DEG, `file pickers: frame ${i} ${error.toFixed(4)} deg from the file`);
  console.log(`file pickers: ${s.frames} frames, ${s.duration.toFixed(2)} s, frame ${i} ` +
              `${error.toExponential(1)} deg from the file`);
  await page.close();
}

try {
  await checkFormat('bvh', files.bvh);
  await checkFormat('glb', files.glb);
  await checkFilePickers();
} finally {
  await browser.close();
  server.close();
}

for (const shot of screenshots) console.log(`screenshot: ${shot}`);
console.log(`browser checks took ${((Date.now() - began) / 1000).toFixed(1)} s`);
fs.rmSync(dataDir, { recursive: true, force: true });
if (failures() > 0) {
  console.error(`${failures()} check(s) failed`);
  process.exit(1);
}
console.log('viewer test passed');
