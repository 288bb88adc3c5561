// Browser test of the web app's views (playwright-core driving Debian's Chromium): click every
// tab, then run the paper's table (Set 1) on the Results tab — it must finish in the browser's
// time slices, with no thread and no panic — and open two lessons by link (#lesson=N).
// egui draws on a canvas, so the app logs "resetlab: mark NAME X Y" for the widgets the test
// clicks, and "resetlab: table done" / "resetlab: lesson N drawn" when they are there.
//
// usage: node .ci/web-tabs.js URL OUTDIR
const path = require('path');
const { chromium } = require(path.join(__dirname, '..', '.tools', 'node_modules', 'playwright-core'));

const [url, outDir] = process.argv.slice(2);
if (!url || !outDir) {
  console.error('usage: node .ci/web-tabs.js URL OUTDIR');
  process.exit(2);
}

function fail(msg, logs) {
  console.error(`web tabs test FAILED: ${msg}`);
  if (logs) console.error(logs.slice(-15).join('\n'));
  process.exit(1);
}

const BAD = /panicked|RuntimeError|unreachable|failed to spawn thread/i;

async function waitFor(logs, re, ms) {
  const t0 = Date.now();
  while (Date.now() - t0 < ms) {
    const hit = logs.find((l) => re.test(l));
    if (hit) return hit;
    if (logs.some((l) => BAD.test(l))) return null;
    await new Promise((r) => setTimeout(r, 100));
  }
  return null;
}

function marks(logs) {
  const m = new Map();
  for (const l of logs) {
    const g = /resetlab: mark (.+) (-?\d+) (-?\d+)$/.exec(l);
    if (g) m.set(g[1], [Number(g[2]), Number(g[3])]);
  }
  return m;
}

(async () => {
  const browser = await chromium.launch({
    executablePath: '/usr/bin/chromium',
    args: ['--no-sandbox', '--enable-unsafe-swiftshader', '--use-angle=swiftshader',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  const logs = [];
  page.on('console', (m) => logs.push(m.text()));
  page.on('pageerror', (e) => logs.push(`pageerror: ${e.message}`));
  await page.goto(url);
  if (!(await waitFor(logs, /resetlab: first frame/, 30000))) fail('no first frame', logs);
  await page.waitForTimeout(500);
  const tabs = [...marks(logs).keys()].filter((k) => k.startsWith('tab:'));
  if (tabs.length < 6) fail(`only ${tabs.length} tabs marked`, logs);
  for (const t of tabs) {
    const [x, y] = marks(logs).get(t);
    await page.mouse.click(x, y);
    await page.waitForTimeout(700);
    if (logs.some((l) => BAD.test(l))) fail(`after clicking ${t}`, logs);
    await page.screenshot({ path: path.join(outDir, `view-${t.slice(4).replace(/ψ/g, 'psi').replace(/[^A-Za-z0-9]+/g, '_')}.png`) });
  }
  console.log(`web tabs test: ${tabs.length} tabs visited (${tabs.map((t) => t.slice(4)).join(', ')})`);
  const results = tabs.find((t) => /Results/.test(t));
  if (!results) fail('no Results tab', logs);
  const [rx, ry] = marks(logs).get(results);
  await page.mouse.click(rx, ry);
  if (!(await waitFor(logs, /resetlab: mark table:Set 1 /, 10000))) fail('no Set 1 button', logs);
  await page.waitForTimeout(3000); // the checks arrive and move the button: use its last place
  const [sx, sy] = marks(logs).get('table:Set 1');
  const t0 = Date.now();
  await page.mouse.click(sx, sy);
  const done = await waitFor(logs, /resetlab: table done: \d+ rows/, 240000);
  if (!done) fail('the paper table did not finish in the browser', logs);
  console.log(`web tabs test: ${done.replace(/^.*resetlab: /, '')} in ${((Date.now() - t0) / 1000).toFixed(1)} s`);
  for (const n of [1, 6]) {
    await page.goto(`${url}#lesson=${n}`);
    await page.reload();
    const hit = await waitFor(logs, new RegExp(`resetlab: lesson ${n} drawn`), 30000);
    if (!hit) fail(`#lesson=${n} was not drawn`, logs);
    console.log(`web tabs test: ${hit.replace(/^.*resetlab: /, '')}`);
    await page.screenshot({ path: path.join(outDir, `lesson-${n}.png`) });
  }
  if (logs.some((l) => BAD.test(l))) fail('panic in the console', logs);
  console.log('web tabs test passed');
  await browser.close();
})().catch((e) => fail(e.stack || String(e)));
