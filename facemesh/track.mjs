// Face landmarks for headmotion's video importer (src/motion/formats/video).
//
//   ffmpeg -i clip.mp4 -f rawvideo -pix_fmt rgba - |
//     node facemesh/track.mjs --width W --height H [--max-faces N] [--chromium PATH]
//
// Reads raw RGBA frames of W x H from standard input and writes, for each frame in order, one
// line "frame INDEX FACES" followed by FACES lines of 468 x, y, z triples (MediaPipe Face Mesh's
// normalised landmarks: x and y in [0, 1] of the image width and height, y down; z in the units
// of x, smaller toward the camera). Face Mesh runs in headless Chromium (playwright-core), with
// CPU inference: on a machine without a GPU it is several times faster than WebGL on the
// software renderer. The page fetches frames from, and posts landmarks to, a server on
// 127.0.0.1 that lives as long as this process.
//
// HEADMOTION_FACEMESH_TIMING=1 prints where the page's time went (ms per frame) at the end.
//
// Exit codes: 0 done; 2 bad arguments; 3 a prerequisite missing (one line on standard error
// naming what to install); 4 the browser or the face mesh failed.
import fs from 'node:fs';
import http from 'node:http';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const meshDir = path.join(here, 'node_modules', '@mediapipe', 'face_mesh');
const playwrightEntry = path.join(here, 'node_modules', 'playwright-core', 'index.mjs');

function fail(code, message) {
  process.stderr.write(`${message}\n`);
  process.exit(code);
}

function arg(name, fallback) {
  const i = process.argv.indexOf(name);
  return i >= 0 && i + 1 < process.argv.length ? process.argv[i + 1] : fallback;
}

const width = Number(arg('--width', '0'));
const height = Number(arg('--height', '0'));
const maxFaces = Number(arg('--max-faces', '3'));
const chromiumPath = arg('--chromium', process.env.CHROMIUM || '/usr/bin/chromium');
if (!Number.isInteger(width) || !Number.isInteger(height) || width < 16 || height < 16 ||
    width > 8192 || height > 8192) {
  fail(2, `facemesh: --width and --height must be whole numbers of pixels in [16, 8192]`);
}
if (!Number.isInteger(maxFaces) || maxFaces < 1 || maxFaces > 8) {
  fail(2, `facemesh: --max-faces must be 1 to 8`);
}
if (!fs.existsSync(chromiumPath)) {
  fail(3, `Chromium not found at ${chromiumPath} (apt-get install chromium)`);
}
for (const [dir, name] of [[meshDir, '@mediapipe/face_mesh'],
                           [path.dirname(playwrightEntry), 'playwright-core']]) {
  if (!fs.existsSync(path.join(dir, 'package.json'))) {
    fail(3, `npm package ${name} missing in ${path.join(here, 'node_modules')} ` +
            `(make facemesh-deps, or npm ci --prefix ${here})`);
  }
}

// ---------------------------------------------------------------------------------------------
// Frames from standard input, handed out one at a time; reading pauses while a few wait.

const frameBytes = width * height * 4;
// Frames go to the page, and landmarks come back, in batches: a round trip between the page
// and this process costs tens of milliseconds on a loaded machine, more than a frame's work.
const kBatch = 8;
const waiting = [];  // Complete frames not yet fetched by the page.
let partial = [];
let partialBytes = 0;
let inputEnded = false;
let pendingFetch = null;  // A page request waiting for the next frame.

function deliver() {
  if (!pendingFetch) return;
  if (waiting.length > 0) {
    const res = pendingFetch;
    pendingFetch = null;
    const batch = waiting.splice(0, kBatch);
    res.writeHead(200, { 'Content-Type': 'application/octet-stream' });
    res.end(Buffer.concat(batch));
    if (waiting.length < 2 * kBatch) process.stdin.resume();
  } else if (inputEnded) {
    const res = pendingFetch;
    pendingFetch = null;
    res.writeHead(204);
    res.end();
  }
}

process.stdin.on('data', (chunk) => {
  let offset = 0;
  while (offset < chunk.length) {
    const take = Math.min(frameBytes - partialBytes, chunk.length - offset);
    partial.push(chunk.subarray(offset, offset + take));
    partialBytes += take;
    offset += take;
    if (partialBytes === frameBytes) {
      waiting.push(Buffer.concat(partial, frameBytes));
      partial = [];
      partialBytes = 0;
    }
  }
  if (waiting.length >= 4 * kBatch) process.stdin.pause();
  deliver();
});
process.stdin.on('end', () => {
  inputEnded = true;  // A trailing incomplete frame is dropped: ffmpeg writes whole frames.
  deliver();
});

// ---------------------------------------------------------------------------------------------
// Landmarks to standard output, in frame order.

let framesWritten = 0;
let finish;
const finished = new Promise((resolve) => { finish = resolve; });

function writeResult(body) {
  // body: {faces: [[x0, y0, z0, x1, ...], ...]}
  const faces = body.faces || [];
  let text = `frame ${framesWritten} ${faces.length}\n`;
  for (const face of faces) {
    text += face.map((v) => (Number.isFinite(v) ? v.toPrecision(6) : 'nan')).join(' ') + '\n';
  }
  framesWritten += 1;
  return process.stdout.write(text);
}

const page = `<!doctype html><html><head><meta charset="utf-8">
<script src="/mesh/face_mesh.js"></script></head><body><canvas id="c"></canvas><script>
(async () => {
  const canvas = document.getElementById('c');
  canvas.width = ${width}; canvas.height = ${height};
  const context = canvas.getContext('2d', { willReadFrequently: true });
  let latest = null;
  const spent = { wait: 0, draw: 0, send: 0, post: 0, frames: 0 };
  let clock = performance.now();
  const lap = (key) => { const now = performance.now(); spent[key] += now - clock; clock = now; };
  const mesh = new FaceMesh({ locateFile: (file) => '/mesh/' + file });
  // minDetectionConfidence is left at its default: setting it aborts the first send() in this
  // release (a RET_CHECK in tensors_to_detections_calculator).
  mesh.setOptions({ maxNumFaces: ${maxFaces}, refineLandmarks: false, selfieMode: false,
                    useCpuInference: true });
  mesh.onResults((results) => { latest = results; });
  try {
    await mesh.initialize();
    let next = fetch('/frame');
    let posted = Promise.resolve();
    const frameBytes = ${width} * ${height} * 4;
    for (;;) {
      const response = await next;
      if (response.status === 204) break;
      const bytes = await response.arrayBuffer();
      next = fetch('/frame');
      lap('wait');
      const results = [];
      for (let offset = 0; offset + frameBytes <= bytes.byteLength; offset += frameBytes) {
        const pixels = new Uint8ClampedArray(bytes, offset, frameBytes);
        context.putImageData(new ImageData(pixels, ${width}, ${height}), 0, 0);
        lap('draw');
        latest = null;
        await mesh.send({ image: canvas });
        lap('send');
        const faces = [];
        for (const face of (latest && latest.multiFaceLandmarks) || []) {
          const flat = new Array(face.length * 3);
          for (let i = 0; i < face.length; ++i) {
            flat[3 * i] = face[i].x; flat[3 * i + 1] = face[i].y; flat[3 * i + 2] = face[i].z;
          }
          faces.push(flat);
        }
        results.push({ faces });
        spent.frames += 1;
      }
      // In order: each batch's landmarks are posted after the previous batch's arrived.
      await posted;
      posted = fetch('/result', { method: 'POST', body: JSON.stringify(results) });
      lap('post');
    }
    await posted;
    await fetch('/done', { method: 'POST', body: JSON.stringify({ spent }) });
  } catch (e) {
    await fetch('/error', { method: 'POST', body: JSON.stringify({ message: String(e) }) });
  }
})();
</script></body></html>`;

const types = { '.js': 'text/javascript', '.wasm': 'application/wasm', '.data': 'application/octet-stream',
                '.binarypb': 'application/octet-stream' };

const server = http.createServer((req, res) => {
  const url = req.url.split('?')[0];
  if (req.method === 'GET' && url === '/') {
    res.writeHead(200, { 'Content-Type': 'text/html' });
    res.end(page);
  } else if (req.method === 'GET' && url === '/frame') {
    pendingFetch = res;
    deliver();
  } else if (req.method === 'GET' && url.startsWith('/mesh/')) {
    const name = path.basename(url);
    const file = path.join(meshDir, name);
    if (!fs.existsSync(file)) { res.writeHead(404); res.end(); return; }
    res.writeHead(200, { 'Content-Type': types[path.extname(name)] || 'application/octet-stream' });
    fs.createReadStream(file).pipe(res);
  } else if (req.method === 'POST') {
    const chunks = [];
    req.on('data', (c) => chunks.push(c));
    req.on('end', () => {
      const body = JSON.parse(Buffer.concat(chunks).toString() || '{}');  // From our own page.
      const reply = () => { res.writeHead(200); res.end(); };
      if (url === '/result') {
        let flowing = true;
        for (const result of body) flowing = writeResult(result);
        if (flowing) reply(); else process.stdout.once('drain', reply);
      } else {
        reply();
        if (url === '/done' && process.env.HEADMOTION_FACEMESH_TIMING && body.spent) {
          // Where the page's time went, ms per frame (wall time in the page).
          const { frames, ...stages } = body.spent;
          const parts = Object.entries(stages).map(([k, v]) => `${k} ${(v / Math.max(1, frames)).toFixed(1)}`);
          process.stderr.write(`facemesh: ${frames} frames, ms per frame: ${parts.join(', ')}\n`);
        }
        finish(url === '/done' ? null : body.message || 'unknown error');
      }
    });
  } else {
    res.writeHead(404);
    res.end();
  }
});

await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
const origin = `http://127.0.0.1:${server.address().port}`;

let browser;
try {
  const { chromium } = await import(playwrightEntry);
  browser = await chromium.launch({ executablePath: chromiumPath, args: ['--no-sandbox'] });
  const tab = await browser.newPage();
  tab.on('pageerror', (e) => finish(String(e)));
  tab.on('crash', () => finish('the page crashed'));
  await tab.goto(origin + '/');
  const error = await finished;
  if (error) throw new Error(error);
} catch (e) {
  if (browser) await browser.close().catch(() => {});
  fail(4, `facemesh: ${String(e.message || e).split('\n')[0]}`);
}
await browser.close();
server.close();
process.stdout.write('', () => process.exit(0));
