// Browser test and benchmark of the Map view (playwright-core driving Debian's Chromium).
// 1. A 16 × 16 phase-margin map opened by link, computed by the web workers and again with
//    `?map-workers=0` by the page's own slices: the app logs each finished map's path and a
//    fingerprint of its cells (values' bits and reasons), which must be equal.
// 2. The 64 × 64 pseudo-sensitivity map (200 frequencies, 15 harmonics) with the workers: the
//    time to the first whole coarse map and to the final map, and the frame-ms / raf-ms figures
//    of the dashboard test while it refines. Fails if the workers did not run, if the two paths
//    differ, if a map did not finish, or if the frames' p95 exceeds 16 ms while a map refines.
//
// usage: node .ci/web-map.js DIST_DIR LINKS.json [OUTDIR]
// LINKS.json: written by RESETLAB_MAP_LINKS_JSON=FILE cargo test -p resetlab --test map_view map_links
const fs = require('fs');
const path = require('path');
const { chromium } = require(path.join(__dirname, '..', '.tools', 'node_modules', 'playwright-core'));
const { serve, stats } = require('./web-common.js');

const [dist, linksPath, outDir = 'target/web-test'] = process.argv.slice(2);
if (!dist || !linksPath) {
  console.error('usage: node .ci/web-map.js DIST_DIR LINKS.json [OUTDIR]');
  process.exit(2);
}
const links = JSON.parse(fs.readFileSync(linksPath, 'utf8'));
fs.mkdirSync(outDir, { recursive: true });

function fail(msg) {
  console.error(`web map test FAILED: ${msg}`);
  process.exit(1);
}

(async () => {
  const server = await serve(dist);
  const base = `http://127.0.0.1:${server.address().port}/`;
  const browser = await chromium.launch({
    executablePath: '/usr/bin/chromium',
    args: ['--no-sandbox', '--enable-unsafe-swiftshader', '--use-angle=swiftshader',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  const logs = [];
  const page = await (await browser.newContext({ viewport: { width: 1280, height: 800 } })).newPage();
  page.on('console', (m) => logs.push(m.text()));
  page.on('pageerror', (e) => logs.push(`pageerror: ${e}`));
  const cores = await page.evaluate(() => navigator.hardwareConcurrency).catch(() => '?');

  // Open `url`, record frames from the first frame on, wait for the map to finish.
  async function run(url, what, timeoutS) {
    const from = logs.length;
    await page.goto('about:blank');
    await page.goto(url);
    const since = () => logs.slice(from);
    const t0 = Date.now();
    let recording = false;
    for (;;) {
      const l = since();
      if (l.some((x) => /panicked|pageerror/.test(x))) {
        fs.writeFileSync(path.join(outDir, 'map-console.log'), logs.join('\n'));
        fail(`${what}: panic (see map-console.log)`);
      }
      if (!recording && l.some((x) => x.includes('resetlab: first frame'))) {
        await page.evaluate(() => {
          window.__resetlabFrames = [];
          window.__raf = [];
          let last = performance.now();
          const tick = (t) => { window.__raf.push(t - last); last = t; requestAnimationFrame(tick); };
          requestAnimationFrame(tick);
        });
        recording = true;
      }
      const done = l.find((x) => x.includes('resetlab-map done'));
      if (done) {
        const coarse = l.find((x) => x.includes('resetlab-map coarse')) || '';
        const frames = recording ? await page.evaluate(() => window.__resetlabFrames || []) : [];
        const raf = recording ? (await page.evaluate(() => window.__raf || [])).slice(1) : [];
        await page.evaluate(() => { window.__resetlabFrames = undefined; });
        const field = (line, k) => ((line.match(new RegExp(`${k}=([^ ]+)`)) || [])[1]);
        return {
          path: (done.match(/path=(.*?) cells=/) || [])[1],
          cells: Number(field(done, 'cells')),
          fingerprint: field(done, 'fingerprint'),
          ms: Number(field(done, 'ms')),
          coarseMs: Number(field(coarse, 'ms')),
          coarseStride: field(coarse, 'stride'),
          frameMs: stats(frames.slice(1).map((r) => r[0])),
          rafMs: stats(raf),
        };
      }
      if (Date.now() - t0 > timeoutS * 1000) {
        fs.writeFileSync(path.join(outDir, 'map-console.log'), logs.join('\n'));
        fail(`${what}: the map did not finish in ${timeoutS} s`);
      }
      await page.waitForTimeout(50);
    }
  }

  const w = await run(`${base}#${links.small}`, '16×16 with workers', 120);
  const s = await run(`${base}?map-workers=0#${links.small}`, '16×16 in slices', 180);
  console.log(`map 16×16 phase margin: ${w.path} ${w.ms} ms (fingerprint ${w.fingerprint}), ${s.path} ${s.ms} ms (fingerprint ${s.fingerprint})`);
  if (!/^workers/.test(w.path || '')) fail(`the workers did not run (path ${w.path})`);
  if (s.path !== 'slices') fail(`?map-workers=0 did not keep the page's slices (path ${s.path})`);
  if (w.cells !== 256 || s.cells !== 256) fail('a 16×16 map has 256 cells');
  if (w.fingerprint !== s.fingerprint) fail('the workers and the slices computed different maps');

  const b = await run(`${base}#${links.bench}`, '64×64 pseudo-sensitivity', 600);
  console.log(`map 64×64 pseudo-sensitivity (200 freqs × 15 harmonics), navigator.hardwareConcurrency ${cores}, ${b.path}: first whole coarse map (stride ${b.coarseStride}) ${b.coarseMs} ms, final map ${b.ms} ms`);
  console.log(`map refining: frame-ms ${b.frameMs.text}`);
  console.log(`map refining: raf-ms ${b.rafMs.text}`);
  await page.screenshot({ path: path.join(outDir, 'map.png') });
  fs.writeFileSync(path.join(outDir, 'map-console.log'), logs.join('\n'));
  await browser.close();
  server.close();
  if (b.cells !== 4096) fail('the 64×64 map has 4096 cells');
  if (b.frameMs.p95 > 16) fail(`frames p95 ${b.frameMs.p95.toFixed(1)} ms > 16 ms while the map refines`);
  console.log('web map test passed');
})().catch((e) => fail(e.stack || String(e)));
