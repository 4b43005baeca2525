// `pinhole serve` end to end in Debian's Chromium, driven by playwright-core
// (scripts/test installs both). The server runs on loopback on a port of
// its own choosing and is stopped with SIGINT (Ctrl-C) at the end; every
// wait is bounded.
//
// PINHOLE_BIN: the binary (default target/debug/pinhole).
// PINHOLE_SCREENSHOTS=1: also write docs/serve*.png.
// PINHOLE_E2E_RESULTS=FILE: write the measured figures as JSON.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn, execFileSync } from 'node:child_process';
import { mkdtempSync, writeFileSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const here = dirname(fileURLToPath(import.meta.url));
const root = resolve(here, '../../..');
const bin = process.env.PINHOLE_BIN || join(root, 'target/debug/pinhole');
const work = mkdtempSync(join(tmpdir(), 'pinhole-e2e-'));
const results = {};
let server, url, browser, page;

const CUBE = (() => {
  let s = '';
  for (const z of [0, 1]) for (const y of [0, 1]) for (const x of [0, 1]) s += `v ${x} ${y} ${z}\n`;
  for (const f of [[1, 3, 4, 2], [5, 6, 8, 7], [1, 2, 6, 5], [3, 7, 8, 4], [1, 5, 7, 3], [2, 4, 8, 6]]) s += `f ${f.join(' ')}\n`;
  return s;
})();

before(async () => {
  const models = join(work, 'models');
  execFileSync('mkdir', ['-p', models]);
  writeFileSync(join(models, 'cube.obj'), CUBE);
  server = spawn(bin, ['serve', '--port', '0', '--models', models], { stdio: ['ignore', 'pipe', 'pipe'] });
  server.stderrText = '';
  server.stderr.on('data', (d) => (server.stderrText += d));
  url = await new Promise((ok, fail) => {
    const timer = setTimeout(() => fail(new Error('the server printed no URL in 60 s')), 60_000);
    let out = '';
    server.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/(http:\/\/127\.0\.0\.1:\d+\/)/);
      if (m) {
        clearTimeout(timer);
        ok(m[1]);
      }
    });
    server.on('exit', (code) => fail(new Error(`the server exited (${code}): ${server.stderrText}`)));
  });
  browser = await chromium.launch({
    executablePath: '/usr/bin/chromium',
    headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking'],
    timeout: 60_000,
  });
  page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  page.setDefaultTimeout(120_000);
  page.on('pageerror', (e) => console.error('page error:', e.message));
});

after(async () => {
  if (browser) await browser.close();
  if (server && server.exitCode === null) {
    const exited = new Promise((ok) => server.on('exit', (code, signal) => ok({ code, signal })));
    server.kill('SIGINT');
    const how = await Promise.race([exited, new Promise((ok) => setTimeout(() => ok(null), 20_000))]);
    if (how === null) server.kill('SIGKILL');
    results.stopped_cleanly = how !== null && how.code === 0;
  }
  if (process.env.PINHOLE_E2E_RESULTS) writeFileSync(process.env.PINHOLE_E2E_RESULTS, JSON.stringify(results, null, 2));
  console.log('figures:', JSON.stringify(results));
  rmSync(work, { recursive: true, force: true });
  // Ctrl-C stops the server cleanly (exit status 0).
  assert.equal(results.stopped_cleanly, true, `the server did not stop on SIGINT: ${server && server.stderrText}`);
});

/// Waits until the page has the complete frame (or error) of request `id`.
async function frameOf(id) {
  await page.waitForFunction(
    (id) => {
      const v = window.pinholeViewer;
      return v.doneMs.has(id) || (v.last && v.last.id === id && v.last.error);
    },
    id,
    { timeout: 120_000 },
  );
  return page.evaluate(() => window.pinholeViewer.last);
}

const latest = () => page.evaluate(() => window.pinholeViewer.latestId);

/// The canvas pixels, RGBA.
const canvasPixels = () =>
  page.evaluate(() => {
    const c = document.getElementById('frame');
    return Array.from(c.getContext('2d').getImageData(0, 0, c.width, c.height).data);
  });

/// Sets the camera through the page's own fields.
async function setCamera(eye, target, fov) {
  await page.fill('#eye', eye);
  await page.fill('#target', target);
  await page.fill('#up', '0,1,0');
  await page.fill('#fov', fov);
  await page.dispatchEvent('#fov', 'change');
  return frameOf(await latest());
}

async function setSetting(name, value) {
  const selector = `#setting-${name}`;
  const tag = await page.$eval(selector, (e) => e.tagName);
  if (tag === 'SELECT') await page.selectOption(selector, value);
  else {
    await page.fill(selector, value);
    await page.dispatchEvent(selector, 'change');
  }
  return frameOf(await latest());
}

/// How many of the canvas's pixels differ from `pinhole render` with the
/// same camera, size and flags (the PNG decoded by the browser itself).
async function differsFromCli(flags, size) {
  const out = join(work, 'cli.png');
  execFileSync(bin, ['render', '--eye', '4,3,6', '--target', '0,0.5,0', '--up', '0,1,0', '--fov', '30', '--size', size, '-o', out, ...flags], { stdio: 'pipe' });
  const png = readFileSync(out).toString('base64');
  return page.evaluate(async (png) => {
    const img = new Image();
    img.src = `data:image/png;base64,${png}`;
    await img.decode();
    const c = document.getElementById('frame');
    const off = new OffscreenCanvas(c.width, c.height);
    const octx = off.getContext('2d');
    octx.drawImage(img, 0, 0);
    const a = octx.getImageData(0, 0, c.width, c.height).data;
    const b = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let diff = 0;
    for (let i = 0; i < a.length; i++) if (a[i] !== b[i]) diff++;
    return { diff, width: img.naturalWidth, height: img.naturalHeight };
  }, png);
}

test('the page loads, with a control for every setting of the table', async () => {
  await page.goto(`${url}?size=320x180`);
  await page.waitForFunction(() => window.pinholeViewer.ready && window.pinholeViewer.complete >= 1);
  const cliRows = execFileSync(bin, ['settings']).toString().split('\n').filter((l) => l.startsWith('| `--'));
  const controls = await page.$$eval('[data-setting]', (els) => els.map((e) => e.dataset.setting));
  assert.equal(controls.length, cliRows.length, 'one control per row of `pinhole settings`');
  for (const row of cliRows) {
    const flag = row.match(/`--([a-z-]+)/)[1];
    assert.ok(controls.includes(flag.replaceAll('-', '_')), flag);
  }
  assert.equal(await page.$eval('#error', (e) => e.hidden), true);
});

test('the canvas shows the pixels of `pinhole render` with the same camera and settings', async () => {
  await setCamera('4,3,6', '0,0.5,0', '30');
  let r = await differsFromCli([], '320x180');
  assert.equal(r.width, 320);
  assert.equal(r.diff, 0, 'raster, defaults');
  await setSetting('shading', 'flat');
  const flat = await canvasPixels();
  r = await differsFromCli(['--shading', 'flat'], '320x180');
  assert.equal(r.diff, 0, 'flat shading');
  await setSetting('shading', 'depth');
  const depth = await canvasPixels();
  r = await differsFromCli(['--shading', 'depth'], '320x180');
  assert.equal(r.diff, 0, 'the depth shading mode');
  assert.notDeepEqual(flat, depth);
  await setSetting('shading', '');
  await setSetting('renderer', 'trace');
  r = await differsFromCli(['--renderer', 'trace'], '320x180');
  assert.equal(r.diff, 0, 'ray tracer, assembled from its bands');
  await setSetting('renderer', '');
});

test('a drag turns the view and the camera shown', async () => {
  const before = await page.$eval('#eye', (e) => e.value);
  const pixels = await canvasPixels();
  const box = await page.locator('#stage').boundingBox();
  const [x, y] = [box.x + box.width / 2, box.y + box.height / 2];
  await page.mouse.move(x, y);
  await page.mouse.down();
  for (let i = 1; i <= 10; i++) await page.mouse.move(x + 12 * i, y + 3 * i);
  await page.mouse.up();
  await frameOf(await latest());
  const after = await page.$eval('#eye', (e) => e.value);
  assert.notEqual(after, before);
  assert.notDeepEqual(await canvasPixels(), pixels);
  // The target stays; the distance to it too (an orbit).
  assert.equal(await page.$eval('#target', (e) => e.value), '0,0.5,0');
  const dist = (s) => Math.hypot(...s.split(',').map(Number).map((v, i) => v - [0, 0.5, 0][i]));
  assert.ok(Math.abs(dist(after) - dist(before)) < 1e-3);
  // Shift-drag pans: the target moves.
  await page.keyboard.down('Shift');
  await page.mouse.move(x, y);
  await page.mouse.down();
  await page.mouse.move(x + 40, y);
  await page.mouse.up();
  await page.keyboard.up('Shift');
  await frameOf(await latest());
  assert.notEqual(await page.$eval('#target', (e) => e.value), '0,0.5,0');
  await page.click('#reset');
  await frameOf(await latest());
});

test('a bad upload shows the loader message and the server goes on', async () => {
  await page.setInputFiles('#upload', { name: 'broken.obj', mimeType: 'text/plain', buffer: Buffer.from('v 0 0 0\nf 1 2 9\n') });
  await page.waitForFunction(() => !document.getElementById('error').hidden);
  const text = await page.$eval('#error', (e) => e.textContent);
  assert.match(text, /broken\.obj/);
  await page.setInputFiles('#upload', { name: 'cube.obj', mimeType: 'text/plain', buffer: Buffer.from(CUBE) });
  await page.waitForFunction(() => document.getElementById('model-name').textContent.includes('cube.obj'));
  await frameOf(await latest());
  assert.equal(await page.$eval('#error', (e) => e.hidden), true);
  // A model from the folder's list.
  await page.selectOption('#models', 'cube.obj');
  await page.waitForFunction(() => document.getElementById('model-name').textContent.includes('12 triangles'));
  await page.selectOption('#builtins', 'default');
  await page.waitForFunction(() => document.getElementById('model-name').textContent.includes('builtin:default'));
  await frameOf(await latest());
});

test('stage views: depth, normals, ids, wireframe overlay, live statistics', async () => {
  await setCamera('4,3,6', '0,0.5,0', '30');
  await page.selectOption('#view', 'depth');
  await frameOf(await latest());
  // The depth view against the depth array the server renders.
  const monotone = await page.evaluate(async (q) => {
    const buf = await (await fetch(`/api/render?${q}&format=npy`)).arrayBuffer();
    const headerLen = new DataView(buf).getUint16(8, true);
    const depth = new Float32Array(buf, 10 + headerLen);
    const c = document.getElementById('frame');
    const px = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    const pairs = [];
    let background = 0;
    for (let i = 0; i < depth.length; i++) {
      if (Number.isFinite(depth[i])) pairs.push([depth[i], px[4 * i]]);
      else if (px[4 * i] === 0) background++;
      else return { bad: `background pixel ${i} is ${px[4 * i]}` };
    }
    pairs.sort((a, b) => a[0] - b[0]);
    for (let i = 1; i < pairs.length; i++) if (pairs[i][1] > pairs[i - 1][1]) return { bad: `grey rises with depth at ${pairs[i]}` };
    return { visible: pairs.length, background, nearest: pairs[0][1], farthest: pairs[pairs.length - 1][1] };
  }, 'width=320&height=180&eye=4,3,6&target=0,0.5,0&up=0,1,0&fov=30');
  assert.equal(monotone.bad, undefined, monotone.bad);
  assert.ok(monotone.visible > 1000 && monotone.nearest === 255 && monotone.farthest === 32, JSON.stringify(monotone));

  await page.selectOption('#view', 'normals');
  await frameOf(await latest());
  let px = await canvasPixels();
  let unit = 0, lit = 0;
  for (let i = 0; i < px.length; i += 4) {
    if (px[i] + px[i + 1] + px[i + 2] === 0) continue;
    lit++;
    const n = [0, 1, 2].map((k) => (px[i + k] / 255) * 2 - 1);
    if (Math.abs(Math.hypot(...n) - 1) < 0.02) unit++;
  }
  assert.ok(lit > 1000 && unit / lit > 0.99, `normals: ${unit} of ${lit} unit length`);

  await page.selectOption('#view', 'instances');
  await frameOf(await latest());
  px = await canvasPixels();
  const colours = new Set();
  for (let i = 0; i < px.length; i += 4) colours.add((px[i] << 16) | (px[i + 1] << 8) | px[i + 2]);
  // The built-in scene's objects and the background, each one colour.
  assert.ok(colours.size >= 3 && colours.size <= 16, `instance colours: ${colours.size}`);
  await page.selectOption('#view', 'triangles');
  await frameOf(await latest());
  px = await canvasPixels();
  const tris = new Set();
  for (let i = 0; i < px.length; i += 4) tris.add((px[i] << 16) | (px[i + 1] << 8) | px[i + 2]);
  assert.ok(tris.size > colours.size, `triangle colours ${tris.size} > instance colours ${colours.size}`);
  await page.selectOption('#view', 'color');

  await page.check('#overlay');
  const header = await frameOf(await latest());
  assert.ok(header.wireframe.length >= 4 * 12, 'segments');
  const drawn = await page.evaluate(() => {
    const c = document.getElementById('wire');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 3; i < d.length; i += 4) if (d[i]) n++;
    return n;
  });
  assert.ok(drawn > 200, `overlay pixels: ${drawn}`);
  await page.uncheck('#overlay');
  await frameOf(await latest());

  await page.check('#show-stats');
  const stats1 = await page.$eval('#stats', (e) => (e.hidden ? null : e.textContent));
  assert.match(stats1, /binned|triangles/i);
  await setCamera('1,1,8', '0,0.5,0', '30');
  const stats2 = await page.$eval('#stats', (e) => e.textContent);
  assert.notEqual(stats1, stats2, 'the statistics follow the view');
  await page.uncheck('#show-stats');
  if (process.env.PINHOLE_SCREENSHOTS) {
    // At the window's own size: the depth buffer under the clipped wireframe.
    await page.goto(url);
    await page.waitForFunction(() => window.pinholeViewer.ready && window.pinholeViewer.complete >= 1);
    await page.selectOption('#view', 'depth');
    await page.check('#overlay');
    await frameOf(await latest());
    await page.screenshot({ path: join(root, 'docs/serve-stages.png') });
    await page.goto(`${url}?size=320x180`);
    await page.waitForFunction(() => window.pinholeViewer.ready && window.pinholeViewer.complete >= 1);
  }
});

test('frame rate at 960x540 and the first coarse traced frame', async () => {
  await page.goto(`${url}?size=960x540`);
  await page.waitForFunction(() => window.pinholeViewer.ready && window.pinholeViewer.complete >= 1);
  await setCamera('4,3,6', '0,0.5,0', '30');
  // Camera changes one after another, each waiting for its frame (end to
  // end: request, render, transfer, canvas), for two seconds.
  const raster = await page.evaluate(async () => {
    const v = window.pinholeViewer;
    const t0 = performance.now();
    let n = 0;
    while (performance.now() - t0 < 2000) {
      v.state.camera.eye = [4 * Math.cos(n * 0.05), 3, 6 + Math.sin(n * 0.05)];
      const id = v.request();
      while (!v.doneMs.has(id)) await new Promise((r) => setTimeout(r, 1));
      n++;
    }
    return { frames: n, seconds: (performance.now() - t0) / 1000 };
  });
  results.raster_fps_960x540 = +(raster.frames / raster.seconds).toFixed(1);
  await setSetting('renderer', 'trace');
  const coarse = await page.evaluate(async () => {
    const v = window.pinholeViewer;
    const times = [];
    for (let k = 0; k < 5; k++) {
      v.state.camera.eye = [4, 3 + k * 0.1, 6];
      const id = v.request();
      while (!v.doneMs.has(id)) await new Promise((r) => setTimeout(r, 1));
      times.push([v.firstFrameMs.get(id), v.doneMs.get(id)]);
    }
    return times;
  });
  results.trace_first_coarse_ms_960x540 = coarse.map((t) => +t[0].toFixed(1));
  results.trace_full_ms_960x540 = coarse.map((t) => +t[1].toFixed(1));
  if (process.env.PINHOLE_SCREENSHOTS) {
    await page.goto(url);
    await page.waitForFunction(() => window.pinholeViewer.ready && window.pinholeViewer.complete >= 1);
    // The newest request's frame (a resize after the first frame asks for
    // another, and clears the canvas until it comes), then the shot.
    await page.waitForTimeout(500);
    await frameOf(await latest());
    await page.screenshot({ path: join(root, 'docs/serve.png') });
  }
  assert.ok(raster.frames > 0);
});
