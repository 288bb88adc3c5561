// What the browser tests share: dist/ served on 127.0.0.1 only (a free port), and the
// p50/p95/max of a list of milliseconds.
const fs = require('fs');
const http = require('http');
const path = require('path');

const TYPES = { '.html': 'text/html', '.js': 'text/javascript', '.wasm': 'application/wasm', '.css': 'text/css' };

function serve(dist) {
  const root = path.resolve(dist);
  const server = http.createServer((req, res) => {
    const rel = decodeURIComponent(req.url.split('?')[0].split('#')[0]);
    const file = path.resolve(root, '.' + (rel === '/' ? '/index.html' : rel));
    if (!file.startsWith(root)) {
      res.writeHead(403);
      res.end();
      return;
    }
    fs.readFile(file, (err, data) => {
      if (err) {
        res.writeHead(404);
        res.end();
        return;
      }
      res.writeHead(200, { 'Content-Type': TYPES[path.extname(file)] || 'application/octet-stream' });
      res.end(data);
    });
  });
  return new Promise((resolve) => server.listen(0, '127.0.0.1', () => resolve(server)));
}

// { text: 'p50=… p95=… max=…', p95 } of `v` (ms).
function stats(v) {
  if (v.length === 0) return { text: 'p50=- p95=- max=-', p95: 0 };
  const s = [...v].sort((a, b) => a - b);
  const q = (p) => s[Math.min(s.length - 1, Math.floor(p * (s.length - 1) + 0.5))];
  return { text: `p50=${q(0.5).toFixed(1)} p95=${q(0.95).toFixed(1)} max=${s[s.length - 1].toFixed(1)}`, p95: q(0.95) };
}

module.exports = { serve, stats };
