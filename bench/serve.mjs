// A small static file server for the benchmark's browser runs (not for production): it
// serves one folder, compresses what a real host compresses (gzip, level 6, for text,
// JSON, JavaScript and wasm; images as they are), and counts what it sends, so that a page
// load's bytes on the wire can be read off the server (`stats()`, `reset()`).
//
// Options: `root` (the folder), `isolate` (send COOP/COEP headers: a cross-origin
// isolated page gets performance.now() at 5 µs rather than 100 µs), `gzip` (default on),
// `cache` (Cache-Control as a host sends it, default on; off, every fetch of a file reaches
// the server and is counted), `cors` (Access-Control-Allow-Origin: *, as a CDN sends it).
// The browser tests serve their scratch sites with it too (tests/browser/harness.mjs).
import { createServer } from 'node:http';
import { readFile, stat } from 'node:fs/promises';
import { extname, join, normalize, resolve, sep } from 'node:path';
import { gzipSync } from 'node:zlib';

const TYPES = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.json': 'application/json',
  '.wasm': 'application/wasm',
  '.svg': 'image/svg+xml',
  '.png': 'image/png',
  '.csv': 'text/csv; charset=utf-8',
  '.txt': 'text/plain; charset=utf-8',
  '.map': 'application/json',
};
const COMPRESSIBLE = /^(text\/|application\/(json|wasm)|image\/svg)/;
/** The gzip level of the served files: zlib's default, what hosts commonly use. */
export const GZIP_LEVEL = 6;

export async function serve({ root, isolate = false, gzip = true, cache: cacheable = true, cors = false }) {
  const base = resolve(root);
  const cache = new Map();
  let log = [];
  const origin = cors ? { 'Access-Control-Allow-Origin': '*' } : {};
  const server = createServer(async (req, res) => {
    const url = new URL(req.url, 'http://localhost');
    let path = normalize(join(base, decodeURIComponent(url.pathname)));
    if (path !== base && !path.startsWith(base + sep)) {
      res.writeHead(403, origin).end();
      return;
    }
    try {
      if ((await stat(path)).isDirectory()) path = join(path, 'index.html');
      const type = TYPES[extname(path)] ?? 'application/octet-stream';
      let entry = cache.get(path);
      if (!entry) {
        const raw = await readFile(path);
        entry = { raw, gz: gzip && COMPRESSIBLE.test(type) ? gzipSync(raw, { level: GZIP_LEVEL }) : null };
        cache.set(path, entry);
      }
      const useGzip = entry.gz && /\bgzip\b/.test(req.headers['accept-encoding'] ?? '');
      const body = useGzip ? entry.gz : entry.raw;
      const headers = { ...origin, 'Content-Type': type, 'Content-Length': body.length, Vary: 'Accept-Encoding' };
      // Cacheable like a real host's assets: a second request of a file within one load
      // (a worker's copy of the wasm) is served from the browser's cache.
      if (cacheable) headers['Cache-Control'] = 'public, max-age=600';
      if (useGzip) headers['Content-Encoding'] = 'gzip';
      if (isolate) {
        headers['Cross-Origin-Opener-Policy'] = 'same-origin';
        headers['Cross-Origin-Embedder-Policy'] = 'require-corp';
      }
      res.writeHead(200, headers);
      res.end(req.method === 'HEAD' ? undefined : body);
      log.push({ path: url.pathname, bytes: req.method === 'HEAD' ? 0 : body.length, raw: entry.raw.length, gzip: !!useGzip });
    } catch {
      res.writeHead(404, origin).end('not found');
      log.push({ path: url.pathname, bytes: 0, raw: 0, status: 404 });
    }
  });
  await new Promise((r) => server.listen(0, '127.0.0.1', r));
  const { port } = server.address();
  return {
    url: `http://127.0.0.1:${port}/`,
    /** The requests served since the last reset: `{ path, bytes (as sent), raw, gzip }`. */
    stats: () => log.slice(),
    reset: () => {
      log = [];
    },
    close: () => new Promise((r) => server.close(r)),
  };
}
