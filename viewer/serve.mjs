// A small static file server for the viewer, with byte ranges (browsers need them to seek in
// audio; python3 -m http.server has none, so seeking there jumps back to the start).
//
//   node viewer/serve.mjs [--port 8000] [--host 127.0.0.1] [--root DIR]
//
// serves DIR (default: the repository) and prints the viewer's address. The end-to-end test
// imports startServer() to serve the repository plus its temporary files.

import fs from 'node:fs';
import http from 'node:http';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const TYPES = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript', '.mjs': 'text/javascript',
  '.css': 'text/css', '.json': 'application/json', '.wav': 'audio/wav', '.mp3': 'audio/mpeg',
  '.ogg': 'audio/ogg', '.flac': 'audio/flac', '.m4a': 'audio/mp4', '.bvh': 'text/plain',
  '.glb': 'model/gltf-binary', '.gltf': 'model/gltf+json', '.csv': 'text/csv',
  '.png': 'image/png', '.svg': 'image/svg+xml',
};

// mounts: { '/prefix/': directory, '/exact/path': file }, looked at before `root`.
function resolve(urlPath, root, mounts) {
  let decoded;
  try {
    decoded = decodeURIComponent(urlPath.split('?')[0]);
  } catch {
    return null;
  }
  if (decoded.includes('\0')) return null;
  let base = root;
  let rest = decoded.slice(1);
  for (const [prefix, target] of Object.entries(mounts)) {
    if (prefix.endsWith('/') && decoded.startsWith(prefix)) {
      base = target;
      rest = decoded.slice(prefix.length);
      break;
    }
    if (decoded === prefix) return target;
  }
  const file = path.resolve(base, rest);
  if (file !== base && !file.startsWith(base + path.sep)) return null;  // no way out of base
  try {
    const stat = fs.statSync(file);
    if (stat.isDirectory()) {
      // A folder without its slash would resolve the page's relative links one level up.
      if (!decoded.endsWith('/')) return { redirect: `${decoded}/` };
      const index = path.join(file, 'index.html');
      return fs.existsSync(index) ? index : null;
    }
  } catch {
    return null;
  }
  return file;
}

function handle(request, response, root, mounts) {
  const file = resolve(request.url, root, mounts);
  if (file && file.redirect) {
    const query = request.url.includes('?') ? request.url.slice(request.url.indexOf('?')) : '';
    response.writeHead(301, { Location: encodeURI(file.redirect) + query }).end();
    return;
  }
  let stat = null;
  try {
    stat = file ? fs.statSync(file) : null;
  } catch {
    stat = null;
  }
  if (!stat || !stat.isFile()) {
    response.writeHead(404, { 'Content-Type': 'text/plain' }).end('not found');
    return;
  }
  const headers = {
    'Content-Type': TYPES[path.extname(file).toLowerCase()] || 'application/octet-stream',
    'Accept-Ranges': 'bytes',
    'Cache-Control': 'no-store',
  };
  const range = /^bytes=(\d*)-(\d*)$/.exec(request.headers.range || '');
  if (range && (range[1] || range[2])) {
    let start = range[1] ? Number(range[1]) : stat.size - Number(range[2]);
    let end = range[1] && range[2] ? Number(range[2]) : stat.size - 1;
    start = Math.max(0, start);
    end = Math.min(end, stat.size - 1);
    if (start > end) {
      response.writeHead(416, { 'Content-Range': `bytes */${stat.size}` }).end();
      return;
    }
    response.writeHead(206, {
      ...headers, 'Content-Range': `bytes ${start}-${end}/${stat.size}`,
      'Content-Length': end - start + 1,
    });
    if (request.method === 'HEAD') return response.end();
    fs.createReadStream(file, { start, end }).pipe(response);
    return;
  }
  response.writeHead(200, { ...headers, 'Content-Length': stat.size });
  if (request.method === 'HEAD') return response.end();
  fs.createReadStream(file).pipe(response);
}

// Starts serving; resolves to { server, origin } once listening (port 0: any free port).
export async function startServer({ root, mounts = {}, port = 0, host = '127.0.0.1' }) {
  const absoluteRoot = path.resolve(root);
  const absoluteMounts = Object.fromEntries(
    Object.entries(mounts).map(([prefix, target]) => [prefix, path.resolve(target)]));
  const server = http.createServer((request, response) =>
    handle(request, response, absoluteRoot, absoluteMounts));
  await new Promise((ready, fail) => {
    server.once('error', fail);
    server.listen(port, host, ready);
  });
  return { server, origin: `http://${host}:${server.address().port}` };
}

const isMain = process.argv[1] && path.resolve(process.argv[1]) === fileURLToPath(import.meta.url);
if (isMain) {
  const arg = (name, fallback) => {
    const i = process.argv.indexOf(name);
    return i >= 0 && i + 1 < process.argv.length ? process.argv[i + 1] : fallback;
  };
  const root = arg('--root', path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..'));
  const { origin } = await startServer({
    root, port: Number(arg('--port', '8000')), host: arg('--host', '127.0.0.1'),
  });
  console.log(`serving ${path.resolve(root)} at ${origin}`);
  console.log(`viewer: ${origin}/viewer/   (Ctrl-C to stop)`);
}
