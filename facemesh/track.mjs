// Face landmarks for headmotion's video importer (src/motion/formats/video).
//
//   ffmpeg -i clip.mp4 -f rawvideo -pix_fmt rgba - |
//     node facemesh/track.mjs --width W --height H [--max-faces N] [--pages N] [--chromium PATH]
//
// Reads raw RGBA frames of W x H from standard input and writes, for each frame in order, one
// line "frame INDEX FACES" followed by FACES lines of 468 x, y, z triples (MediaPipe Face Mesh's
// normalised landmarks: x and y in [0, 1] of the image width and height, y down; z in the units
// of x, smaller toward the camera). Face Mesh runs in headless Chromium, with CPU inference: on
// a machine without a GPU it is several times faster than WebGL on the software renderer. The
// pages fetch frames from, and post landmarks to, a server on 127.0.0.1 that lives as long as
// this process.
//
// Frames go out in batches of consecutive frames. With --pages N (default 1), N pages share
// them, batch b going to page b % N; each page is a renderer process of its own, so they run in
// parallel, and the landmarks are written in frame order. There a batch starts with the frame
// before it (a warm-up, its landmarks not written), so that Face Mesh's tracking enters the
// batch as it would running through the clip in one piece. On the 2-core machine one page costs
// less CPU per frame and, with other work running, is faster: the second core serves the page's
// frame loader, the browser's GPU and network processes, ffmpeg and this process.
//
// Faces: Face Mesh tracks up to --max-faces faces and, while it tracks fewer, runs its face
// detector on every frame. So each page has two: a tracker for one face (no detector while it
// holds the face) and a survey with the full count, run on the first frame of every batch
// (every kBatch frames, about 0.5 s at 30 fps) and on the frame after the tracker lost the face.
// When the survey sees several faces, it tracks them all for the rest of that batch and all are
// written; otherwise only the tracked face is. The importer links faces over time and fits the
// largest consistent one.
//
// HEADMOTION_FACEMESH_TIMING=1 prints where the pages' time went (ms per frame) at the end.
//
// Exit codes: 0 done; 2 bad arguments; 3 a prerequisite missing (one line on standard error
// naming what to install); 4 the browser or the face mesh failed.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import http from 'node:http';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const meshDir = path.join(here, 'node_modules', '@mediapipe', 'face_mesh');

let browser = null;  // The Chromium child process.
let profileDir = null;

// The browser runs in a process group of its own, all of which is killed at the end.
function killBrowser() {
  if (!browser || browser.pid === undefined) return;
  try { process.kill(-browser.pid, 'SIGKILL'); } catch { /* Gone already. */ }
}

function removeProfile() {
  if (!profileDir) return;
  try {
    fs.rmSync(profileDir, { recursive: true, force: true, maxRetries: 5 });
    profileDir = null;
  } catch { /* A process still writing into it; retried on the way out. */ }
}

function cleanUp() {
  killBrowser();
  removeProfile();
}

function fail(code, message) {
  process.stderr.write(`${message}\n`);
  cleanUp();
  process.exit(code);
}

// On a signal: the browser killed, and its profile removed once its processes have gone.
let stopping = false;
async function interrupted() {
  stopping = true;
  killBrowser();
  for (let i = 0; i < 20 && profileDir; ++i) {
    await new Promise((resolve) => setTimeout(resolve, 100));
    removeProfile();
  }
  fail(130, 'facemesh: interrupted');
}

function arg(name, fallback) {
  const i = process.argv.indexOf(name);
  return i >= 0 && i + 1 < process.argv.length ? process.argv[i + 1] : fallback;
}

const width = Number(arg('--width', '0'));
const height = Number(arg('--height', '0'));
const maxFaces = Number(arg('--max-faces', '3'));
const pages = Number(arg('--pages', '1'));
const chromiumPath = arg('--chromium', process.env.CHROMIUM || '/usr/bin/chromium');
if (!Number.isInteger(width) || !Number.isInteger(height) || width < 16 || height < 16 ||
    width > 8192 || height > 8192) {
  fail(2, `facemesh: --width and --height must be whole numbers of pixels in [16, 8192]`);
}
if (!Number.isInteger(maxFaces) || maxFaces < 1 || maxFaces > 8) {
  fail(2, `facemesh: --max-faces must be 1 to 8`);
}
if (!Number.isInteger(pages) || pages < 1 || pages > 8) {
  fail(2, `facemesh: --pages must be 1 to 8`);
}
if (!fs.existsSync(chromiumPath)) {
  fail(3, `Chromium not found at ${chromiumPath} (apt-get install chromium)`);
}
if (!fs.existsSync(path.join(meshDir, 'package.json'))) {
  fail(3, `npm package @mediapipe/face_mesh missing in ${path.join(here, 'node_modules')} ` +
          `(make facemesh-deps, or npm ci --prefix ${here})`);
}

// ---------------------------------------------------------------------------------------------
// Frames from standard input, handed out a batch at a time; reading pauses while a few wait.

const frameBytes = width * height * 4;
// A round trip between a page and this process costs tens of milliseconds on a loaded machine,
// more than a frame's work: frames travel in batches.
const kBatch = 16;
// Batch b goes to page b % pages, so that each page's frames, and so the landmarks, are the same
// from run to run.
const frames = new Map();  // Frame index -> pixels, until its batch (and the next) is handed out.
// Frame buffers are reused: fresh memory for every frame costs more in page faults than the copy.
const spare = [];
let partial = null;
let partialBytes = 0;
let inputEnded = false;
let framesRead = 0;
const sent = new Set();  // Batches whose response has been written out.
const kHeldFrames = (2 * pages + 1) * kBatch;  // Reading pauses with this many frames held.

// Frame f back to the spare buffers.
function release(f) {
  const buffer = frames.get(f);
  if (!buffer) return;
  spare.push(buffer);
  frames.delete(f);
}
const pendingFetches = new Map();  // Page -> its request waiting for its next batch.
const nextBatch = Array.from({ length: pages }, (_, i) => i);  // Page -> its next batch.

function deliver() {
  for (const [page, res] of pendingFetches) {
    const b = nextBatch[page];
    const first = b * kBatch;
    const end = Math.min(first + kBatch, framesRead);
    if (end - first < kBatch && !inputEnded) continue;
    pendingFetches.delete(page);
    if (end <= first) {
      res.writeHead(204);
      res.end();
      continue;
    }
    nextBatch[page] += pages;
    const warmUp = first > 0 && pages > 1;
    const count = end - first + (warmUp ? 1 : 0);
    res.writeHead(200, { 'Content-Type': 'application/octet-stream', 'X-First-Frame': String(first),
                         'X-Warm-Up': warmUp ? '1' : '0', 'Content-Length': String(count * frameBytes) });
    for (let f = warmUp ? first - 1 : first; f < end; ++f) res.write(frames.get(f));
    res.end();
    // A batch's frames are done with once it is out, but for its last, which is also the next
    // batch's warm-up.
    res.on('finish', () => {
      sent.add(b);
      for (let f = first; f < end - 1; ++f) release(f);
      if (pages === 1 || sent.has(b + 1)) release(end - 1);
      if (warmUp && sent.has(b - 1)) release(first - 1);
      if (frames.size < kHeldFrames) process.stdin.resume();
    });
  }
  if (frames.size < kHeldFrames) process.stdin.resume();
}

process.stdin.on('data', (chunk) => {
  let offset = 0;
  while (offset < chunk.length) {
    if (!partial) partial = spare.pop() || Buffer.allocUnsafe(frameBytes);
    const take = Math.min(frameBytes - partialBytes, chunk.length - offset);
    chunk.copy(partial, partialBytes, offset, offset + take);
    partialBytes += take;
    offset += take;
    if (partialBytes === frameBytes) {
      frames.set(framesRead, partial);
      framesRead += 1;
      partial = null;
      partialBytes = 0;
    }
  }
  if (frames.size >= kHeldFrames) process.stdin.pause();
  deliver();
});
process.stdin.on('end', () => {
  inputEnded = true;  // A trailing incomplete frame is dropped: ffmpeg writes whole frames.
  deliver();
});

// ---------------------------------------------------------------------------------------------
// Landmarks to standard output, in frame order.

const kValues = 468 * 3;
let framesWritten = 0;
const done = new Map();  // First frame of a batch -> its landmarks, until its turn comes.
let finish;
const finished = new Promise((resolve) => { finish = resolve; });
let pagesDone = 0;
const spentTotal = {};

// A batch's landmarks as the page posts them: per frame a float32 face count, then the faces'
// 1404 values each.
function batchText(first, body) {
  const values = new Float32Array(body.buffer, body.byteOffset, body.byteLength / 4);
  let text = '';
  let at = 0;
  for (let frame = first; at < values.length; ++frame) {
    const faces = values[at++];
    text += `frame ${frame} ${faces}\n`;
    for (let f = 0; f < faces; ++f, at += kValues) {
      const line = new Array(kValues);
      for (let i = 0; i < kValues; ++i) {
        const v = values[at + i];
        line[i] = Number.isFinite(v) ? v.toPrecision(6) : 'nan';
      }
      text += line.join(' ') + '\n';
    }
  }
  return text;
}

function countFrames(body) {
  const values = new Float32Array(body.buffer, body.byteOffset, body.byteLength / 4);
  let frames = 0;
  for (let at = 0; at < values.length; ++frames) at += 1 + values[at] * kValues;
  return frames;
}

// Writes the batches that are next in order; calls reply once standard output has room.
function writeReady(reply) {
  let flowing = true;
  while (done.has(framesWritten)) {
    const body = done.get(framesWritten);
    done.delete(framesWritten);
    const frames = countFrames(body);
    flowing = process.stdout.write(batchText(framesWritten, body));
    framesWritten += frames;
  }
  if (flowing) reply(); else process.stdout.once('drain', reply);
}

// ---------------------------------------------------------------------------------------------
// The page: Face Mesh on the batches it fetches.

const page = `<!doctype html><html><head><meta charset="utf-8">
<script src="/mesh/face_mesh.js"></script></head><body><script>
const report = (message) => fetch('/error', { method: 'POST', body: JSON.stringify({ message }) });
window.addEventListener('error', (e) => report(String(e.message || e)));
window.addEventListener('unhandledrejection', (e) => report(String(e.reason)));
// Headless Chromium opens one page from its command line; the first opens the others, each
// without an opener, so each gets a renderer process of its own.
if (location.search === '?page=0') {
  for (let i = 1; i < ${pages}; ++i) window.open('/?page=' + i, '_blank', 'noopener');
}

// A serialised NormalizedLandmarkList (protocol buffer: field 1, repeated NormalizedLandmark
// {1: x, 2: y, 3: z, 4: visibility, 5: presence, all float}) into out[at...] as x, y, z.
function decodeLandmarks(bytes, out, at) {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  let p = 0;
  const varint = () => {
    let value = 0;
    for (let shift = 0; ; shift += 7) {
      const b = bytes[p++];
      value += (b & 127) * 2 ** shift;
      if (!(b & 128)) return value;
    }
  };
  const skip = (type) => {
    if (type === 0) varint();
    else if (type === 1) p += 8;
    else if (type === 2) p += varint();
    else if (type === 5) p += 4;
    else throw new Error('bad landmark data');
  };
  let count = 0;
  while (p < bytes.length) {
    const key = varint();
    if (key !== 10) { skip(key & 7); continue; }
    const end = p + varint();
    const point = [NaN, NaN, NaN];
    while (p < end) {
      const k = varint();
      if ((k & 7) === 5 && (k >> 3) >= 1 && (k >> 3) <= 3) {
        point[(k >> 3) - 1] = view.getFloat32(p, true);
        p += 4;
      } else {
        skip(k & 7);
      }
    }
    if (count < 468) out.set(point, at + 3 * count);
    count += 1;
  }
  if (count !== 468) throw new Error('face mesh gave ' + count + ' landmarks');
}

(async () => {
  const spent = { wait: 0, send: 0, survey: 0, post: 0, frames: 0 };
  let clock = performance.now();
  const lap = (key) => { const now = performance.now(); spent[key] += now - clock; clock = now; };
  // Only the landmarks are asked for: the default listener also draws every frame's image into
  // a canvas, which on the software renderer costs as much as the landmarks.
  const make = (faces) => {
    const mesh = new FaceMesh({
      locateFile: (file) => '/mesh/' + file,
      listeners: [{ wants: ['multi_face_landmarks'],
                    outs: { faces: { type: 'proto_list', stream: 'multi_face_landmarks' } } }],
    });
    // minDetectionConfidence is left at its default: setting it aborts the first send() in this
    // release (a RET_CHECK in tensors_to_detections_calculator).
    mesh.setOptions({ maxNumFaces: faces, refineLandmarks: false, selfieMode: false,
                      useCpuInference: true });
    let latest = [];
    // The serialised landmarks live in the module's memory, which later frames reuse (and its
    // growth detaches): they are decoded at once.
    mesh.onResults((results) => {
      latest = (results.faces || []).map((bytes) => {
        const face = new Float32Array(${kValues});
        decodeLandmarks(bytes, face, 0);
        return face;
      });
    });
    return {
      async run(image) {
        latest = [];
        await mesh.send({ image });
        return latest;
      },
      initialize: () => mesh.initialize(),
    };
  };
  // The tracker follows one face; the survey, on some frames, looks for all of them.
  const tracker = make(1);
  const survey = ${maxFaces} > 1 ? make(${maxFaces}) : null;
  // A face's box centre and size (normalised).
  const box = (face) => {
    let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    for (let i = 0; i < face.length; i += 3) {
      x0 = Math.min(x0, face[i]); x1 = Math.max(x1, face[i]);
      y0 = Math.min(y0, face[i + 1]); y1 = Math.max(y1, face[i + 1]);
    }
    return { x: (x0 + x1) / 2, y: (y0 + y1) / 2, size: Math.max(x1 - x0, y1 - y0) };
  };
  // Faces whose centres lie within half a face of an earlier one's left out: the survey may see
  // one face twice, where its previous run left it and where it is now.
  const distinct = (faces) => {
    const kept = [];
    const boxes = [];
    for (const face of faces) {
      const b = box(face);
      if (boxes.every((c) => Math.hypot(c.x - b.x, c.y - b.y) > 0.5 * Math.max(c.size, b.size))) {
        boxes.push(b);
        kept.push(face);
      }
    }
    return kept;
  };
  try {
    await tracker.initialize();
    if (survey) await survey.initialize();
    const frameBytes = ${frameBytes};
    // Batches are fetched by a worker, so that their bytes arrive while this thread runs Face
    // Mesh (reading a response body here would wait for the batch in hand to be done).
    const loader = new Worker('/loader.js' + location.search);
    const arrived = [];
    let wake = null;
    loader.onmessage = (e) => { arrived.push(e.data); if (wake) { wake(); wake = null; } };
    loader.onerror = (e) => report('frame loader: ' + String(e.message || e));
    const nextBatch = async () => {
      while (arrived.length === 0) await new Promise((resolve) => { wake = resolve; });
      loader.postMessage(null);
      return arrived.shift();
    };
    let posted = Promise.resolve();
    let lost = true;
    for (;;) {
      const batch = await nextBatch();
      if (!batch.bytes) break;
      const { first, warmUp, bytes, length } = batch;
      lap('wait');
      const frames = length / frameBytes - (warmUp ? 1 : 0);
      const out = [];
      let outLength = 0;
      let several = false;  // This batch's frames show several faces: the survey tracks them all.
      for (let k = warmUp ? -1 : 0; k < frames; ++k) {
        const pixels = new Uint8ClampedArray(bytes, (k + (warmUp ? 1 : 0)) * frameBytes, frameBytes);
        const image = new ImageData(pixels, ${width}, ${height});
        let faces;
        if (several) {
          faces = distinct(await survey.run(image));
          lap('survey');
        } else {
          faces = await tracker.run(image);
          lap('send');
          if (k < 0) continue;
          if (survey && (k === 0 || lost)) {
            const all = distinct(await survey.run(image));
            lap('survey');
            const others = distinct(faces.concat(all)).length - faces.length;
            several = faces.length + others > 1;
            if (several || faces.length === 0) faces = all;
          }
        }
        faces = faces.slice(0, ${maxFaces});
        lost = faces.length === 0;
        out.push(faces);
        outLength += 1 + faces.length * ${kValues};
        spent.frames += 1;
      }
      loader.postMessage(bytes, [bytes]);
      const values = new Float32Array(outLength);
      let at = 0;
      for (const faces of out) {
        values[at++] = faces.length;
        for (const face of faces) { values.set(face, at); at += ${kValues}; }
      }
      // One batch's landmarks in flight at a time.
      await posted;
      posted = fetch('/result?first=' + first, { method: 'POST', body: values.buffer });
      lap('post');
    }
    await posted;
    await fetch('/done', { method: 'POST', body: JSON.stringify({ spent }) });
  } catch (e) {
    await report(String(e && e.stack || e));
  }
})();
</script></body></html>`;

// The page's frame loader: fetches the page's next batch while the page works on one.
const loader = `
// Buffers come back from the page when it is done with them, to be filled again.
const spare = [];
let ended = false;
async function load() {
  if (ended) return;
  const response = await fetch('/frame' + location.search);
  if (response.status === 204) {
    ended = true;
    postMessage({ bytes: null });
    return;
  }
  const first = Number(response.headers.get('X-First-Frame'));
  const warmUp = response.headers.get('X-Warm-Up') === '1';
  const length = Number(response.headers.get('Content-Length'));
  const at = spare.findIndex((b) => b.byteLength >= length);
  let buffer = at >= 0 ? spare.splice(at, 1)[0] : new ArrayBuffer(length);
  const reader = response.body.getReader({ mode: 'byob' });
  let offset = 0;
  while (offset < length) {
    const { value, done } = await reader.read(new Uint8Array(buffer, offset, length - offset));
    if (done) throw new Error('a batch of frames ended early');
    buffer = value.buffer;
    offset += value.byteLength;
  }
  postMessage({ first, warmUp, bytes: buffer, length }, [buffer]);
}
onmessage = (e) => {
  if (e.data) spare.push(e.data); else load();
};
load();
`;

const types = { '.js': 'text/javascript', '.wasm': 'application/wasm', '.data': 'application/octet-stream',
                '.binarypb': 'application/octet-stream' };

let lastRequest = Date.now();
const server = http.createServer((req, res) => {
  lastRequest = Date.now();
  const url = req.url.split('?')[0];
  if (req.method === 'GET' && url === '/') {
    res.writeHead(200, { 'Content-Type': 'text/html' });
    res.end(page);
  } else if (req.method === 'GET' && url === '/loader.js') {
    res.writeHead(200, { 'Content-Type': 'text/javascript' });
    res.end(loader);
  } else if (req.method === 'GET' && url === '/frame') {
    const page = Number(new URL(req.url, origin).searchParams.get('page'));
    if (!(Number.isInteger(page) && page >= 0 && page < pages)) { res.writeHead(404); res.end(); return; }
    pendingFetches.set(page, res);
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
      const body = Buffer.concat(chunks);
      const reply = () => { res.writeHead(200); res.end(); };
      if (url === '/result') {
        const first = Number(new URL(req.url, origin).searchParams.get('first'));
        // A copy aligned for Float32Array.
        const aligned = new Uint8Array(body.length);
        aligned.set(body);
        done.set(first, aligned);
        writeReady(reply);
        return;
      }
      const message = JSON.parse(body.toString() || '{}');  // From our own page.
      reply();
      if (url === '/done') {
        for (const [k, v] of Object.entries(message.spent || {})) spentTotal[k] = (spentTotal[k] || 0) + v;
        pagesDone += 1;
        if (pagesDone === pages) finish(null);
      } else {
        finish(message.message || 'unknown error');
      }
    });
  } else {
    res.writeHead(404);
    res.end();
  }
});

await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
const origin = `http://127.0.0.1:${server.address().port}`;

// Chromium is started directly, without a driver: the pages report errors and the end of their
// work to the server themselves, and a page that crashes or hangs stops making requests. The
// DevTools pipe (file descriptors 3 and 4) is only there to close the browser: it exits when
// told to, or when the pipe closes because this process has ended.
const kSilenceLimitMs = 120000;
const watchdog = setInterval(() => {
  if (Date.now() - lastRequest > kSilenceLimitMs) finish('the page stopped responding');
}, 1000);
// Profiles left by a tracker that was killed (SIGKILL leaves no time to clean up; its browser
// exits when the DevTools pipe closes) are removed: each names its owner's process id.
for (const name of fs.readdirSync(os.tmpdir())) {
  if (!name.startsWith('headmotion-facemesh-')) continue;
  const dir = path.join(os.tmpdir(), name);
  try {
    const owner = Number(fs.readFileSync(path.join(dir, 'owner.pid'), 'utf8'));
    if (!(owner > 0) || owner === process.pid) continue;
    try { process.kill(owner, 0); continue; } catch (e) { if (e.code !== 'ESRCH') continue; }
    fs.rmSync(dir, { recursive: true, force: true });
  } catch { /* Not ours to judge, or being removed. */ }
}
profileDir = fs.mkdtempSync(path.join(os.tmpdir(), 'headmotion-facemesh-'));
fs.writeFileSync(path.join(profileDir, 'owner.pid'), String(process.pid));
process.on('exit', cleanUp);
for (const signal of ['SIGINT', 'SIGTERM', 'SIGHUP']) process.on(signal, interrupted);
let browserErrors = '';
browser = spawn(chromiumPath, [
  '--headless', '--no-sandbox', `--user-data-dir=${profileDir}`, '--remote-debugging-pipe',
  '--no-first-run', '--no-default-browser-check', '--disable-extensions',
  '--disable-background-networking', '--disable-component-update', '--disable-sync',
  '--disable-default-apps', '--disable-breakpad', '--mute-audio', '--disable-gpu-compositing',
  '--use-angle=swiftshader-webgl', '--disable-background-timer-throttling',
  '--disable-renderer-backgrounding', '--disable-popup-blocking', `${origin}/?page=0`,
], { stdio: ['ignore', 'ignore', 'pipe', 'pipe', 'pipe'], detached: true });
browser.stderr.on('data', (d) => { browserErrors = (browserErrors + d.toString()).slice(-4000); });
browser.stdio[4].resume();  // DevTools replies, not needed.
browser.stdio[3].on('error', () => {});
browser.on('error', (e) => finish(`cannot start ${chromiumPath}: ${e.message}`));
const exited = new Promise((resolve) => browser.once('exit', resolve));
browser.on('exit', (code, signal) => {
  if (stopping) return;
  const why = browserErrors.split('\n').map((l) => l.trim()).filter((l) => l && !l.startsWith('[')).pop();
  finish(`the browser exited (${signal || 'code ' + code})${why ? ': ' + why : ''}`);
});
const error = await finished;
clearInterval(watchdog);
if (error) fail(4, `facemesh: ${String(error).split('\n')[0]}`);
if (process.env.HEADMOTION_FACEMESH_TIMING) {
  // Where the pages' time went, ms per frame (wall time in the pages, summed over them).
  const { frames, ...stages } = spentTotal;
  const parts = Object.entries(stages).map(([k, v]) => `${k} ${(v / Math.max(1, frames)).toFixed(1)}`);
  process.stderr.write(`facemesh: ${frames} frames, ${pages} pages, ms per frame: ${parts.join(', ')}\n`);
}
browser.stdio[3].end(JSON.stringify({ id: 1, method: 'Browser.close' }) + '\0');
await Promise.race([exited, new Promise((resolve) => setTimeout(resolve, 10000))]);
server.close();
killBrowser();  // Any helper process left.
for (let i = 0; i < 20 && profileDir; ++i) {
  removeProfile();
  if (profileDir) await new Promise((resolve) => setTimeout(resolve, 100));
}
process.stdout.write('', () => process.exit(0));
