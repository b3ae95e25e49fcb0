// Plays head motion written by `headmotion synth` (BVH, glTF or GLB) on a simple head, in
// sync with its audio. The audio element's clock is the master: every frame the animation
// mixer is set to audio.currentTime, so pausing, seeking and scrubbing the audio move the head.
//
// Files come from the two file inputs or from the page's query: ?motion=URL&audio=URL
// (URLs relative to this page). window.headmotionViewer exposes the state for tests.

import * as THREE from 'three';
import { BVHLoader } from 'three/addons/loaders/BVHLoader.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

const HEAD_NAME = 'head';
// The head pivot on the fixed body: the top of the neck, metres.
const NECK_TOP = new THREE.Vector3(0, 0.1, 0);
const DEG = 180 / Math.PI;

const dom = {
  stage: document.getElementById('stage'),
  status: document.getElementById('status'),
  yaw: document.getElementById('yaw'),
  pitch: document.getElementById('pitch'),
  roll: document.getElementById('roll'),
  motionFile: document.getElementById('motion-file'),
  audioFile: document.getElementById('audio-file'),
  motionName: document.getElementById('motion-name'),
  audioName: document.getElementById('audio-name'),
  play: document.getElementById('play'),
  scrub: document.getElementById('scrub'),
  time: document.getElementById('time'),
  audio: document.getElementById('audio'),
  liveRow: document.getElementById('live-row'),
  delay: document.getElementById('delay'),
};

// ---------------------------------------------------------------------------------------------
// Scene: a fixed torso and neck, the motion file's skeleton on top, our head on its head joint.

const renderer = new THREE.WebGLRenderer({ antialias: true, alpha: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
renderer.outputColorSpace = THREE.SRGBColorSpace;
renderer.shadowMap.enabled = true;
renderer.shadowMap.type = THREE.PCFSoftShadowMap;
dom.stage.appendChild(renderer.domElement);

const scene = new THREE.Scene();

// Front, slightly to the subject's left (+X), a little above eye level.
const camera = new THREE.PerspectiveCamera(30, 1, 0.01, 20);
camera.position.set(0.5, 0.3, 1.15);
const lookTarget = new THREE.Vector3(0, 0.13, 0);
camera.lookAt(lookTarget);

scene.add(new THREE.HemisphereLight(0xf4f6ff, 0x5b5148, 1.4));
const keyLight = new THREE.DirectionalLight(0xffffff, 2.2);
keyLight.position.set(0.8, 1.2, 1.4);
keyLight.castShadow = true;
keyLight.shadow.mapSize.set(2048, 2048);
keyLight.shadow.camera.left = -0.4;
keyLight.shadow.camera.right = 0.4;
keyLight.shadow.camera.top = 0.4;
keyLight.shadow.camera.bottom = -0.4;
keyLight.shadow.camera.near = 0.5;
keyLight.shadow.camera.far = 4;
keyLight.shadow.bias = -0.0002;
keyLight.shadow.normalBias = 0.002;
keyLight.shadow.radius = 4;
scene.add(keyLight);
const rimLight = new THREE.DirectionalLight(0xcfe0ff, 0.8);
rimLight.position.set(-1.0, 0.6, -0.8);
scene.add(rimLight);

const skin = new THREE.MeshStandardMaterial({ color: 0xe0b694, roughness: 0.6 });
const cloth = new THREE.MeshStandardMaterial({ color: 0x3d5a80, roughness: 0.85 });
const dark = new THREE.MeshStandardMaterial({ color: 0x222222, roughness: 0.4 });
const white = new THREE.MeshStandardMaterial({ color: 0xf7f7f2, roughness: 0.3 });
const hair = new THREE.MeshStandardMaterial({ color: 0x4a3426, roughness: 0.9 });
const lips = new THREE.MeshStandardMaterial({ color: 0xb5655a, roughness: 0.6 });

function shaded(geometry, material) {
  const mesh = new THREE.Mesh(geometry, material);
  mesh.castShadow = true;
  mesh.receiveShadow = true;
  return mesh;
}

// The neck joint of the files sits at the origin; the head pivots 10 cm above it.
function buildBody() {
  const body = new THREE.Group();
  body.name = 'body';
  const shoulders = shaded(new THREE.CapsuleGeometry(0.075, 0.26, 8, 24), cloth);
  shoulders.rotation.z = Math.PI / 2;
  shoulders.position.set(0, -0.045, -0.01);
  body.add(shoulders);
  const chest = shaded(new THREE.CylinderGeometry(0.15, 0.13, 0.3, 32), cloth);
  chest.scale.set(1, 1, 0.48);
  chest.position.set(0, -0.2, -0.01);
  body.add(chest);
  const neck = shaded(new THREE.CylinderGeometry(0.05, 0.058, 0.15, 24), skin);
  neck.position.set(0, 0.06, -0.01);
  body.add(neck);
  return body;
}

// The head in the canonical frame: pivot at the origin (top of the neck), +Y up, face on +Z,
// +X the subject's left.
function buildHead() {
  const head = new THREE.Group();
  head.name = 'viewer-head';
  const centre = new THREE.Vector3(0, 0.105, 0.0);

  const skull = shaded(new THREE.SphereGeometry(0.1, 48, 32), skin);
  skull.scale.set(0.86, 1.08, 0.98);
  skull.position.copy(centre);
  head.add(skull);

  const jaw = shaded(new THREE.SphereGeometry(0.066, 32, 24), skin);
  jaw.scale.set(0.9, 0.8, 0.95);
  jaw.position.set(0, 0.05, 0.018);
  head.add(jaw);

  const cap = shaded(new THREE.SphereGeometry(0.104, 48, 24, 0, Math.PI * 2, 0, Math.PI * 0.5),
                     hair);
  cap.scale.set(0.88, 1.1, 1.0);
  cap.rotation.x = -0.35;
  cap.position.set(0, 0.125, -0.008);
  head.add(cap);

  const nose = shaded(new THREE.SphereGeometry(0.02, 24, 16), skin);
  nose.scale.set(0.75, 1.1, 1.0);
  nose.rotation.x = 0.35;
  nose.position.set(0, 0.103, 0.1);
  head.add(nose);

  for (const side of [-1, 1]) {
    const eye = shaded(new THREE.SphereGeometry(0.014, 20, 16), white);
    eye.position.set(side * 0.034, 0.128, 0.083);
    head.add(eye);
    const pupil = shaded(new THREE.SphereGeometry(0.0075, 16, 12), dark);
    pupil.position.set(side * 0.034, 0.128, 0.0955);
    head.add(pupil);
    const brow = shaded(new THREE.BoxGeometry(0.03, 0.005, 0.008), hair);
    brow.position.set(side * 0.035, 0.152, 0.088);
    brow.rotation.z = side * -0.12;
    head.add(brow);
    const ear = shaded(new THREE.SphereGeometry(0.024, 20, 16), skin);
    ear.scale.set(0.45, 1.0, 0.7);
    ear.position.set(side * 0.087, 0.11, -0.005);
    head.add(ear);
  }

  const mouth = shaded(new THREE.CapsuleGeometry(0.005, 0.03, 4, 12), lips);
  mouth.rotation.z = Math.PI / 2;
  mouth.position.set(0, 0.072, 0.091);
  head.add(mouth);
  return head;
}

scene.add(buildBody());
const headModel = buildHead();

// Without a motion file the head rests on the neck, 10 cm up.
const restHead = new THREE.Group();
restHead.position.copy(NECK_TOP);
restHead.add(headModel);
scene.add(restHead);


function resize() {
  const width = dom.stage.clientWidth || window.innerWidth;
  const height = dom.stage.clientHeight || window.innerHeight;
  renderer.setSize(width, height);
  camera.aspect = width / height;
  camera.updateProjectionMatrix();
}
window.addEventListener('resize', resize);
resize();

// ---------------------------------------------------------------------------------------------
// Motion: one loaded file at a time.

const state = {
  ready: false,
  error: null,
  format: null,  // 'bvh' | 'gltf'
  motionName: null,
  audioName: null,
  root: null,       // the file's scene, added under `scene`
  headNode: null,   // the animated head joint / node
  mixer: null,
  clip: null,
  frames: 0,
  fps: 0,
  motionDuration: 0,
  appliedTime: 0,   // the mixer time of the pose on screen
  clockTime: 0,     // playback position when there is no audio
  clockStart: null, // performance.now() at play without audio
  playing: false,
  scrubbing: false,
};

function setStatus(text, isError = false) {
  dom.status.textContent = text;
  dom.status.classList.toggle('error', isError);
}

function extensionOf(name) {
  const clean = name.split(/[?#]/)[0];
  const dot = clean.lastIndexOf('.');
  return dot < 0 ? '' : clean.slice(dot + 1).toLowerCase();
}

// Keyframes per second from a track's times (headmotion writes one key per frame).
function rateOf(clip) {
  const times = clip.tracks.length ? clip.tracks[0].times : [];
  if (times.length < 2) return { frames: times.length, fps: 0 };
  const span = times[times.length - 1] - times[0];
  return { frames: times.length, fps: span > 0 ? (times.length - 1) / span : 0 };
}

function clearMotion() {
  if (state.mixer) state.mixer.stopAllAction();
  if (state.root) scene.remove(state.root);
  Object.assign(state, {
    ready: false, root: null, headNode: null, mixer: null, clip: null, frames: 0, fps: 0,
    motionDuration: 0, appliedTime: 0, format: null,
  });
  headModel.scale.setScalar(1);
  restHead.add(headModel);
}

function loadBvh(text) {
  const result = new BVHLoader().parse(text);
  const bones = result.skeleton.bones;
  const head = bones.find((b) => b.name.toLowerCase() === HEAD_NAME) ?? bones[1] ?? bones[0];
  // headmotion writes centimetres by default (head 10 cm over the neck); metres are accepted.
  const unit = head.position.length() > 1 ? 0.01 : 1;
  const root = new THREE.Group();
  root.name = 'bvh';
  root.scale.setScalar(unit);
  root.add(bones[0]);
  root.skeleton = result.skeleton;  // lets the mixer bind the clip's `.bones[name]` tracks
  headModel.scale.setScalar(1 / unit);
  head.add(headModel);
  return { root, head, clip: result.clip, format: 'bvh' };
}

// basePath: where a .gltf's external buffers are (headmotion embeds them, others may not).
async function loadGltf(data, basePath) {
  const gltf = await new GLTFLoader().parseAsync(data, basePath);
  const root = gltf.scene;
  let head = null;
  root.traverse((o) => {
    if (!head && o.name.toLowerCase() === HEAD_NAME) head = o;
  });
  const clip = gltf.animations.find((a) => a.name === 'head_motion') ?? gltf.animations[0];
  if (!clip) throw new Error('the glTF file has no animation');
  if (!head) {
    // Else the first node the animation rotates.
    const track = clip.tracks.find((t) => t.name.endsWith('.quaternion'));
    const nodeName = track ? track.name.slice(0, -'.quaternion'.length) : '';
    head = root.getObjectByName(nodeName);
  }
  if (!head) throw new Error('no head node in the glTF file');
  // The file's own box head is replaced by ours.
  root.traverse((o) => {
    if (o.isMesh) o.material = new THREE.MeshBasicMaterial({ visible: false });
  });
  headModel.scale.setScalar(1);
  head.add(headModel);
  return { root, head, clip, format: 'gltf' };
}

async function loadMotion(name, fetchBody, basePath = '') {
  clearMotion();
  setStatus(`Loading ${name}…`);
  const ext = extensionOf(name);
  let loaded;
  if (ext === 'bvh') {
    loaded = loadBvh(await fetchBody('text'));
  } else if (ext === 'glb' || ext === 'gltf') {
    loaded = await loadGltf(await fetchBody('arraybuffer'), basePath);
  } else {
    throw new Error(`${name}: not a .bvh, .glb or .gltf file`);
  }
  scene.add(loaded.root);
  const mixer = new THREE.AnimationMixer(loaded.root);
  mixer.clipAction(loaded.clip).play();
  // Stand the head joint's first pose on top of the fixed neck. headmotion's synthesised
  // translation is zero (the head joint at the neck joint), a captured one is not; either way
  // the head moves relative to where it starts.
  mixer.setTime(0);
  loaded.root.updateMatrixWorld(true);
  const start = loaded.head.getWorldPosition(new THREE.Vector3());
  loaded.root.position.add(NECK_TOP.clone().sub(start));
  const { frames, fps } = rateOf(loaded.clip);
  Object.assign(state, {
    root: loaded.root, headNode: loaded.head, mixer, clip: loaded.clip, format: loaded.format,
    frames, fps, motionDuration: loaded.clip.duration, motionName: name, ready: true,
    error: null,
  });
  applyTime(currentTime());
  describe();
}

// The last part of a path or URL: what the picker beside the button shows.
function baseName(name) {
  const clean = String(name).split(/[?#]/)[0];
  return clean.slice(clean.lastIndexOf('/') + 1) || clean;
}

function describe() {
  dom.motionName.textContent = state.ready && state.motionName ? baseName(state.motionName) : 'none';
  dom.motionName.title = state.ready && state.motionName ? state.motionName : '';
  dom.audioName.textContent = state.audioName ? baseName(state.audioName) : 'none';
  dom.audioName.title = state.audioName || '';
  const parts = [];
  if (state.motionName) {
    parts.push(`${state.motionName}: ${state.frames} frames at ${state.fps.toFixed(2)} fps ` +
               `(${state.format.toUpperCase()})`);
  }
  if (state.audioName) parts.push(`audio ${state.audioName}`);
  setStatus(parts.join(' · ') || 'Open a motion file (.bvh, .glb, .gltf) and its audio.');
  const enabled = state.ready;
  dom.play.disabled = !enabled;
  dom.scrub.disabled = !enabled;
  updateControls();
}

function fail(error) {
  state.error = String(error && error.message ? error.message : error);
  setStatus(state.error, true);
  console.error(error);
}

function fetchUrl(url) {
  return async (kind) => {
    const response = await fetch(url);
    if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
    return kind === 'text' ? response.text() : response.arrayBuffer();
  };
}

function readFile(file) {
  return (kind) => (kind === 'text' ? file.text() : file.arrayBuffer());
}

function hasAudio() {
  return Boolean(dom.audio.currentSrc) && !dom.audio.error;
}

function setAudio(url, name) {
  state.audioName = name;
  dom.audio.src = url;
  dom.audio.load();
  describe();
}

// ---------------------------------------------------------------------------------------------
// Clock and controls.

function duration() {
  const audioDuration = hasAudio() && Number.isFinite(dom.audio.duration) ? dom.audio.duration : 0;
  return Math.max(audioDuration, state.motionDuration);
}

function currentTime() {
  if (hasAudio()) return dom.audio.currentTime;
  if (state.playing && state.clockStart !== null) {
    const t = state.clockTime + (performance.now() - state.clockStart) / 1000;
    if (t >= duration()) {
      state.clockTime = duration();
      pause();
    }
    return Math.min(t, duration());
  }
  return state.clockTime;
}

function applyTime(t) {
  if (!state.mixer) return;
  // The clip loops in the mixer: hold the last key instead of wrapping to the first.
  const end = state.motionDuration;
  state.mixer.setTime(Math.max(0, Math.min(t, end > 0 ? end - 1e-6 : 0)));
  state.appliedTime = t;
  const e = new THREE.Euler().setFromQuaternion(state.headNode.quaternion, 'YXZ');
  dom.yaw.textContent = `${(e.y * DEG).toFixed(2)}°`;
  dom.pitch.textContent = `${(e.x * DEG).toFixed(2)}°`;
  dom.roll.textContent = `${(e.z * DEG).toFixed(2)}°`;
}

function formatTime(t) {
  const minutes = Math.floor(t / 60);
  const seconds = t - minutes * 60;
  return `${minutes}:${seconds.toFixed(2).padStart(5, '0')}`;
}

function updateControls() {
  const total = duration();
  const t = currentTime();
  dom.scrub.max = String(total);
  if (!state.scrubbing) dom.scrub.value = String(t);
  dom.time.textContent = `${formatTime(t)} / ${formatTime(total)}`;
  dom.play.textContent = state.playing ? 'Pause' : 'Play';
}

async function play() {
  if (!state.ready) return;
  if (currentTime() >= duration() - 1e-3) seek(0);
  state.playing = true;
  if (hasAudio()) {
    await dom.audio.play();
  } else {
    state.clockStart = performance.now();
  }
  updateControls();
}

function pause() {
  if (hasAudio()) {
    dom.audio.pause();
  } else if (state.clockStart !== null) {
    state.clockTime = Math.min(state.clockTime + (performance.now() - state.clockStart) / 1000,
                               duration());
  }
  state.clockStart = null;
  state.playing = false;
  updateControls();
}

function seek(t) {
  const target = Math.max(0, Math.min(Number(t), duration()));
  if (hasAudio()) dom.audio.currentTime = target;
  state.clockTime = target;
  if (state.clockStart !== null) state.clockStart = performance.now();
  applyTime(target);
  updateControls();
  return state.appliedTime;
}

dom.play.addEventListener('click', () => (state.playing ? pause() : play().catch(fail)));
dom.scrub.addEventListener('pointerdown', () => { state.scrubbing = true; });
dom.scrub.addEventListener('pointerup', () => { state.scrubbing = false; });
dom.scrub.addEventListener('input', () => seek(Number(dom.scrub.value)));
dom.audio.addEventListener('ended', () => { state.playing = false; updateControls(); });
dom.audio.addEventListener('pause', () => { state.playing = false; updateControls(); });
dom.audio.addEventListener('play', () => { state.playing = true; updateControls(); });
dom.audio.addEventListener('loadedmetadata', updateControls);
dom.audio.addEventListener('error', () => fail(`${state.audioName}: the audio cannot be played`));

window.addEventListener('keydown', (event) => {
  if (event.target instanceof HTMLInputElement && event.target.type !== 'range') return;
  const step = state.fps > 0 ? 1 / state.fps : 1 / 30;
  if (event.code === 'Space') {
    event.preventDefault();
    if (state.playing) pause(); else play().catch(fail);
  } else if (event.code === 'ArrowLeft' || event.code === 'ArrowRight') {
    event.preventDefault();
    seek(currentTime() + (event.code === 'ArrowLeft' ? -step : step));
  }
});

dom.motionFile.addEventListener('change', () => {
  const file = dom.motionFile.files[0];
  if (file) loadMotion(file.name, readFile(file)).catch(fail);
});

let audioObjectUrl = null;
dom.audioFile.addEventListener('change', () => {
  const file = dom.audioFile.files[0];
  if (!file) return;
  if (audioObjectUrl) URL.revokeObjectURL(audioObjectUrl);
  audioObjectUrl = URL.createObjectURL(file);
  setAudio(audioObjectUrl, file.name);
});

function frame() {
  if (state.ready && !live.url) applyTime(currentTime());
  updateControls();
  renderer.render(scene, camera);
  requestAnimationFrame(frame);
}
requestAnimationFrame(frame);

// ---------------------------------------------------------------------------------------------
// Read-only hook for tests and scripts.

window.headmotionViewer = {
  get ready() { return state.ready; },
  get error() { return state.error; },
  get format() { return state.format; },
  get frames() { return state.frames; },
  get fps() { return state.fps; },
  get duration() { return duration(); },
  get playing() { return state.playing; },
  get audioReady() { return hasAudio() && dom.audio.readyState >= 1; },
  // The playback clock: the audio's currentTime when there is audio.
  time() { return currentTime(); },
  // The head joint's rotation relative to its parent (the neck), [x, y, z, w], posed at the
  // playback clock as the next drawn frame will be.
  headQuaternion() {
    if (state.ready) applyTime(currentTime());
    const q = state.headNode ? state.headNode.quaternion : new THREE.Quaternion();
    return [q.x, q.y, q.z, q.w];
  },
  // Time and pose together, so that a caller sees a consistent pair during playback.
  sample() {
    const quaternion = this.headQuaternion();
    return { time: state.appliedTime, quaternion };
  },
  seek,
  play: () => play(),
  pause,
};

// ---------------------------------------------------------------------------------------------
// Live mode (?live=ws://127.0.0.1:8765): the head follows the poses `headmotion play --send ws://`
// streams (docs/live.md). The server's hello names its audio, served over HTTP on the same port;
// it plays at the stream's speed and is pulled back to the pose times when it drifts.

const live = {
  url: null,
  connected: false,
  ended: false,
  poses: 0,
  delayMs: null,    // this page's clock minus the server's send time, smoothed
  time: null,       // media time of the last pose
  quaternion: null, // [x, y, z, w] of the last pose
  audioUrl: null,
  audioReady: false,
};
const LIVE_RESYNC_S = 0.15;

function applyLivePose(message) {
  const [w, x, y, z] = message.quaternion_wxyz;
  restHead.quaternion.set(x, y, z, w);
  const [tx, ty, tz] = message.translation_m;
  restHead.position.set(NECK_TOP.x + tx, NECK_TOP.y + ty, NECK_TOP.z + tz);
  live.quaternion = [x, y, z, w];
  live.time = message.time_s;
  live.poses += 1;
  const delay = Date.now() - message.sent_unix_ms;
  live.delayMs = live.delayMs === null ? delay : 0.9 * live.delayMs + 0.1 * delay;
  dom.delay.textContent = `${live.delayMs.toFixed(1)} ms`;
  dom.yaw.textContent = `${message.yaw_deg.toFixed(2)}°`;
  dom.pitch.textContent = `${message.pitch_deg.toFixed(2)}°`;
  dom.roll.textContent = `${message.roll_deg.toFixed(2)}°`;
  dom.time.textContent = formatTime(message.time_s);
  if (live.audioReady && !dom.audio.error) {
    // A looping stream's times run past the audio's end: the audio loops with it.
    const length = dom.audio.duration;
    const target = Number.isFinite(length) && length > 0 ? message.time_s % length : message.time_s;
    if (Math.abs(dom.audio.currentTime - target) > LIVE_RESYNC_S) dom.audio.currentTime = target;
    if (dom.audio.paused) dom.audio.play().catch(() => setStatus('Live: click the page to hear the audio.'));
  }
}

function connectLive(url) {
  live.url = url;
  dom.liveRow.hidden = false;
  if (state.root) state.root.visible = false;
  setStatus(`Live: connecting to ${url}`);
  const socket = new WebSocket(url);
  socket.addEventListener('open', () => {
    live.connected = true;
    setStatus(`Live: ${url}`);
  });
  socket.addEventListener('message', (event) => {
    const message = JSON.parse(event.data);
    if (message.type === 'hello') {
      if (message.audio) {
        const http = new URL(url);
        http.protocol = http.protocol === 'wss:' ? 'https:' : 'http:';
        live.audioUrl = new URL(message.audio, http).href;
        // Played from memory, so that it can be seeked to the pose times (the server answers
        // no byte ranges).
        fetch(live.audioUrl)
          .then((response) => {
            if (!response.ok) throw new Error(`${live.audioUrl}: HTTP ${response.status}`);
            return response.blob();
          })
          .then((blob) => {
            setAudio(URL.createObjectURL(blob), live.audioUrl);
            dom.audio.defaultPlaybackRate = message.speed || 1;
            dom.audio.playbackRate = message.speed || 1;
            dom.audio.addEventListener('loadedmetadata', () => { live.audioReady = true; }, { once: true });
          })
          .catch((error) => setStatus(`Live: ${error.message}`, true));
      }
    } else if (message.type === 'pose') {
      applyLivePose(message);
    } else if (message.type === 'end') {
      live.ended = true;
      dom.audio.pause();
      setStatus(`Live: the stream ended after ${live.poses} poses.`);
    }
  });
  socket.addEventListener('close', () => {
    live.connected = false;
    if (!live.ended) setStatus(`Live: ${url} closed`, true);
  });
  socket.addEventListener('error', () => setStatus(`Live: cannot connect to ${url}`, true));
  document.addEventListener('click', () => { if (live.audioReady) dom.audio.play().catch(() => {}); });
}

window.headmotionViewer.live = {
  get connected() { return live.connected; },
  get ended() { return live.ended; },
  get poses() { return live.poses; },
  get delayMs() { return live.delayMs; },
  get time() { return live.time; },
  get quaternion() { return live.quaternion; },
  get audioUrl() { return live.audioUrl; },
  get audioTime() { return dom.audio.currentTime; },
};

const query = new URLSearchParams(window.location.search);
if (query.get('live')) connectLive(query.get('live'));
if (query.get('audio')) setAudio(query.get('audio'), query.get('audio'));
if (query.get('motion')) {
  const url = query.get('motion');
  const base = new URL(url, window.location.href);
  loadMotion(url, fetchUrl(url), base.href.slice(0, base.href.lastIndexOf('/') + 1)).catch(fail);
}
