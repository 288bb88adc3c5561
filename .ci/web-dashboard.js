// Browser measurement of the dashboard (playwright-core driving Debian's Chromium): hover over
// an empty part of the page for 3 s (the baseline), then drag the λ and the ω_rα slider for 3 s
// each with the mouse held. The app logs the CPU time of its frames (eframe's measure: update,
// tessellation, paint), its own part of it and its live restarts into window.__resetlabFrames
// while that array exists; the page records its requestAnimationFrame intervals (what the user
// sees). Prints per phase:
//   frame-ms p50=X p95=Y max=Z
//   raf-ms p50=X p95=Y max=Z
// and fails if a drag restarted no live simulation (the drag missed its slider). Then opens 24
// mutated links as the page's address: each draws, none panics.
//
// usage: node .ci/web-dashboard.js DIST_DIR SLIDERS.json [OUTDIR]
// SLIDERS.json: the sliders' positions at 1280×800, written by
//   RESETLAB_SLIDERS_JSON=FILE cargo test -p resetlab --test dashboard slider_positions
const fs = require('fs');
const path = require('path');
const { chromium } = require(path.join(__dirname, '..', '.tools', 'node_modules', 'playwright-core'));
const { serve, stats } = require('./web-common.js');

const [dist, slidersPath, outDir = 'target/web-test'] = process.argv.slice(2);
if (!dist || !slidersPath) {
  console.error('usage: node .ci/web-dashboard.js DIST_DIR SLIDERS.json [OUTDIR]');
  process.exit(2);
}
const sliders = JSON.parse(fs.readFileSync(slidersPath, 'utf8'));
fs.mkdirSync(outDir, { recursive: true });

function fail(msg) {
  console.error(`web dashboard test FAILED: ${msg}`);
  process.exit(1);
}

// Deterministic mutations of a `v1=<base64url(JSON)>` link.
function mutatedLinks(link, count) {
  let seed = 12345;
  const rnd = (n) => { seed = (seed * 1103515245 + 12345) % 2147483648; return seed % n; };
  const payload = link.slice(3);
  const json = Buffer.from(payload, 'base64url').toString('utf8');
  const numbers = [...json.matchAll(/-?\d+(\.\d+)?(e-?\d+)?/g)];
  const extremes = ['1e-80', '1e300', '-7', '0', '1e9', '-1e-300', '3.5e12'];
  const enc = (j) => 'v1=' + Buffer.from(j, 'utf8').toString('base64url');
  const out = [];
  for (let k = 0; k < count; k++) {
    const kind = k % 4;
    if (kind === 0) {
      // One base64 character replaced.
      const i = rnd(payload.length);
      const c = 'A_-z09+/='[rnd(9)];
      out.push('v1=' + payload.slice(0, i) + c + payload.slice(i + 1));
    } else if (kind === 1) {
      out.push('v1=' + payload.slice(0, rnd(payload.length)));
    } else {
      // One or two numbers of the state set to extreme values.
      let j = json;
      const picks = Array.from({ length: kind - 1 }, () => numbers[rnd(numbers.length)]);
      // From the last to the first, so that earlier positions stay valid.
      for (const m of [...new Set(picks)].sort((a, b) => b.index - a.index)) {
        j = j.slice(0, m.index) + extremes[rnd(extremes.length)] + j.slice(m.index + m[0].length);
      }
      out.push(enc(j));
    }
  }
  return out;
}

(async () => {
  const server = await serve(dist);
  const url = `http://127.0.0.1:${server.address().port}/`;
  const browser = await chromium.launch({
    executablePath: '/usr/bin/chromium',
    args: ['--no-sandbox', '--enable-unsafe-swiftshader', '--use-angle=swiftshader',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  const page = await (await browser.newContext({ viewport: { width: 1280, height: 800 } })).newPage();
  const logs = [];
  page.on('console', (m) => logs.push(m.text()));
  page.on('pageerror', (e) => logs.push(`pageerror: ${e}`));
  await page.goto(url);
  const t0 = Date.now();
  while (!logs.some((l) => l.includes('resetlab: first frame'))) {
    if (Date.now() - t0 > 60000 || logs.some((l) => /panicked|pageerror/.test(l))) {
      fs.writeFileSync(path.join(outDir, 'dashboard-console.log'), logs.join('\n'));
      fail('the app did not start');
    }
    await page.waitForTimeout(100);
  }
  // Let the start-up work (the first live run) settle.
  await page.waitForTimeout(3000);

  // requestAnimationFrame intervals, recorded by the page itself.
  await page.evaluate(() => {
    window.__raf = [];
    let last = performance.now();
    const tick = (t) => {
      window.__raf.push(t - last);
      last = t;
      requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  });

  // Frame times and live restarts of a phase: the app appends [frame-ms, show-ms, live-starts]
  // per frame to window.__resetlabFrames while that array exists (created here per phase).
  async function phase(name, body) {
    await page.evaluate(() => { window.__raf = []; window.__resetlabFrames = []; });
    await body();
    await page.waitForTimeout(200);
    const raf = (await page.evaluate(() => window.__raf)).slice(1);
    // The first row is the frame before the phase (eframe reports the previous frame's time).
    const rows = (await page.evaluate(() => { const r = window.__resetlabFrames; window.__resetlabFrames = undefined; return r; })).slice(1);
    const ms = rows.map((r) => r[0]);
    const show = rows.map((r) => r[1]);
    const starts = rows.map((r) => r[2]);
    const before = starts.length ? starts[0] : 0;
    console.log(`${name}: frame-ms ${stats(ms).text}`);
    console.log(`${name}: raf-ms ${stats(raf).text}`);
    // The app's own part of frame-ms (layout and computation; the rest is tessellation and paint).
    console.log(`${name}: show-ms ${stats(show).text}`);
    return { ms, raf, starts, before };
  }

  // Move the mouse for `seconds`, one move per animation frame or so; `held` with the button down.
  async function sweep(x0, y, amplitude, seconds, held) {
    await page.mouse.move(x0, y);
    if (held) await page.mouse.down();
    const start = Date.now();
    let k = 0;
    while (Date.now() - start < seconds * 1000) {
      const x = x0 + amplitude * Math.sin(k * 0.15);
      await page.mouse.move(x, y);
      await page.waitForTimeout(16);
      k += 1;
    }
    if (held) await page.mouse.up();
  }

  // Baseline: hovering over the side panel's empty bottom (no widget under the mouse).
  await phase('hover', () => sweep(150, 785, 60, 3, false));
  let ok = true;
  for (const key of ['lambda', 'w_ra']) {
    const s = sliders[key];
    const x0 = s.x + 0.5 * s.w;
    const r = await phase(`drag ${key}`, () => sweep(x0, s.y, 0.4 * s.w, 3, true));
    const restarts = r.starts.length > 0 ? r.starts[r.starts.length - 1] - r.before : 0;
    console.log(`drag ${key}: ${restarts} live restarts`);
    if (restarts < 5) ok = false;
  }
  await page.screenshot({ path: path.join(outDir, 'dashboard.png') });

  // Mutated links opened as the page's own address (a link is decoded and built in the first
  // frame): damaged base64, truncations, and extreme numbers in the JSON. Each must draw a first
  // frame within 20 s with no panic; a refused one says so in a notice.
  const links = mutatedLinks(sliders.link, 24);
  let refused = 0;
  for (const [k, link] of links.entries()) {
    const from = logs.length;
    await page.goto(`${url}#${link}`);
    await page.reload();
    const t1 = Date.now();
    while (!logs.slice(from).some((l) => l.includes('resetlab: first frame'))) {
      if (Date.now() - t1 > 20000) fail(`mutated link ${k} drew no first frame in 20 s: #${link}`);
      if (logs.slice(from).some((l) => /panicked|pageerror/.test(l))) fail(`mutated link ${k} panicked: #${link}`);
      await page.waitForTimeout(50);
    }
    await page.waitForTimeout(300);
    if (logs.slice(from).some((l) => /panicked|pageerror/.test(l))) fail(`mutated link ${k} panicked: #${link}`);
    if (logs.slice(from).some((l) => /resetlab: notice: .*(link|range|build)/.test(l))) refused += 1;
  }
  console.log(`mutated links: ${links.length} opened as the address, ${refused} refused with a notice, no panic`);
  if (refused === 0) fail('no mutated link was refused: the mutations did not reach the decoder');
  fs.writeFileSync(path.join(outDir, 'dashboard-console.log'), logs.join('\n'));
  await browser.close();
  server.close();
  if (logs.some((l) => /panicked|pageerror/.test(l))) fail('panic in the console');
  if (!ok) fail('a drag restarted no live simulation (did it miss the slider?)');
  console.log('web dashboard test passed');
})().catch((e) => fail(e.stack || String(e)));
