// Browser test of the web app's files and links (playwright-core driving Debian's Chromium):
// open a design JSON through the page's file chooser (Ctrl+O), save it back as a download
// (Ctrl+S) and compare, refuse a file that is not a design, and explain a damaged link.
// The app logs each message it shows as "resetlab: notice: ..." (egui draws no DOM text).
//
// usage: node .ci/web-files.js URL DESIGN.json OUTDIR
const fs = require('fs');
const path = require('path');
const { chromium } = require(path.join(__dirname, '..', '.tools', 'node_modules', 'playwright-core'));

const [url, designPath, outDir] = process.argv.slice(2);
if (!url || !designPath || !outDir) {
  console.error('usage: node .ci/web-files.js URL DESIGN.json OUTDIR');
  process.exit(2);
}

// JSON with sorted keys: the CLI prints keys sorted, the app in field order.
function canonical(v) {
  if (Array.isArray(v)) return `[${v.map(canonical).join(',')}]`;
  if (v && typeof v === 'object') {
    return `{${Object.keys(v).sort().map((k) => `${JSON.stringify(k)}:${canonical(v[k])}`).join(',')}}`;
  }
  return JSON.stringify(v);
}

function fail(msg) {
  console.error(`web files test FAILED: ${msg}`);
  process.exit(1);
}

(async () => {
  const browser = await chromium.launch({
    executablePath: '/usr/bin/chromium',
    args: ['--no-sandbox', '--enable-unsafe-swiftshader', '--use-angle=swiftshader',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  const context = await browser.newContext({ acceptDownloads: true, viewport: { width: 1280, height: 800 } });
  const page = await context.newPage();
  const logs = [];
  page.on('console', (m) => logs.push(m.text()));
  page.on('pageerror', (e) => logs.push(`pageerror: ${e}`));

  // Wait for a console line matching `re` that arrived after index `from`.
  async function waitLog(re, from, ms = 30000) {
    const t0 = Date.now();
    while (Date.now() - t0 < ms) {
      const hit = logs.slice(from).find((l) => re.test(l));
      if (hit) return hit;
      if (logs.some((l) => /panicked|pageerror/.test(l))) break;
      await page.waitForTimeout(100);
    }
    fs.writeFileSync(path.join(outDir, 'files-console.log'), logs.join('\n'));
    fail(`no console line matching ${re} (console in ${outDir}/files-console.log)`);
  }

  // Ctrl+O, then the file goes in whichever way rfd asked for it: the browser's file chooser
  // (it had the key press's user activation) or its own overlay with an <input type=file>.
  // A key press that reached the page before the canvas had focus is retried.
  async function openFile(file) {
    const from = logs.length;
    for (let attempt = 0; attempt < 3; attempt++) {
      const chooser = page.waitForEvent('filechooser', { timeout: 8000 }).then((c) => ['chooser', c]);
      const overlay = page.waitForSelector('#rfd-input', { state: 'attached', timeout: 8000 }).then((e) => ['overlay', e]);
      chooser.catch(() => {});
      overlay.catch(() => {});
      await page.mouse.click(1250, 790);
      await page.keyboard.press('Control+o');
      let got;
      try {
        got = await Promise.any([chooser, overlay]);
      } catch (e) {
        continue;
      }
      if (got[0] === 'chooser') {
        await got[1].setFiles(file);
      } else {
        await page.setInputFiles('#rfd-input', file);
      }
      return from;
    }
    fs.writeFileSync(path.join(outDir, 'files-console.log'), logs.join('\n'));
    return fail(`Ctrl+O opened no file chooser in 3 tries (console in ${outDir}/files-console.log)`);
  }

  const t0 = Date.now();
  await page.goto(url);
  await waitLog(/resetlab: first frame/, 0, 60000);
  console.log(`web files test: first frame ${((Date.now() - t0) / 1000).toFixed(2)} s after navigation`);
  // Give the canvas the keyboard: a click on an empty part of the central panel.
  await page.mouse.click(1250, 790);

  // 1. Open a design JSON written by the CLI.
  let from = await openFile(designPath);
  const loaded = await waitLog(/resetlab: notice: (design loaded from|Error)/, from);
  if (!loaded.includes(`design loaded from ${path.basename(designPath)}`)) fail(loaded);

  // 2. Save it back: the download must be the same design.
  const download = page.waitForEvent('download', { timeout: 15000 });
  await page.mouse.click(1250, 790);
  await page.keyboard.press('Control+s');
  const saved = path.join(outDir, 'saved-design.json');
  await (await download).saveAs(saved);
  const want = JSON.parse(fs.readFileSync(designPath, 'utf8'));
  const got = JSON.parse(fs.readFileSync(saved, 'utf8'));
  if (canonical(want) !== canonical(got)) {
    fail(`saved design differs from the opened one (${saved} vs ${designPath})`);
  }

  // 3. A file that is not a design: a message naming it, nothing loaded.
  const bad = path.join(outDir, 'notes.json');
  fs.writeFileSync(bad, 'this is not json');
  from = await openFile(bad);
  const refused = await waitLog(/resetlab: notice: (design loaded from|Error)/, from);
  if (!refused.includes('Error: notes.json is not a design JSON')) fail(refused);

  // 4. A damaged link: a message and the default preset.
  from = logs.length;
  await page.goto(`${url}#v1=%%%damaged`);
  await page.reload();
  const linkMsg = await waitLog(/resetlab: notice: .*link/, from, 60000);
  if (!linkMsg.includes('default preset')) fail(linkMsg);

  await page.screenshot({ path: path.join(outDir, 'files-screenshot.png') });
  await browser.close();
  console.log(`web files test: open, save (download equal to the file), bad file, damaged link: ok; saved ${saved}`);
})().catch((e) => fail(String(e)));
