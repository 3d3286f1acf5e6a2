// Browser tests of the playground in Debian's headless chromium, driven by
// playwright-core. The reference for every number is the native command
// `target/release/bezclip query` on the document saved from the page.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, mkdirSync, readFileSync, writeFileSync, rmSync, statSync, readdirSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { PNG } from 'pngjs';
import { serve, DIST } from '../serve.mjs';

const HERE = fileURLToPath(new URL('.', import.meta.url));
const ROOT = resolve(HERE, '../..');
const BEZCLIP = join(ROOT, 'target/release/bezclip');
const OUT = join(ROOT, 'web/test-output');
const VIEWS = ['fig1', 'fig5-point', 'fig5-circles', 'fig5-metaballs', 'spheres-patch', 'fig6-swept', 'fig7-patches', 'fig7-mesh', 'fig8-metaballs', 'fig9-bounce', 'teapot'];
const FIG5 = ['fig5-point', 'fig5-circles', 'fig5-metaballs'];
/** The 3D views of figures 6 to 9 and the teapot (issue 6). */
const NEW3D = ['fig6-swept', 'fig7-patches', 'fig7-mesh', 'fig8-metaballs', 'fig9-bounce', 'teapot'];

let server, browser, base, profile; // browser: the persistent context

before(async () => {
  mkdirSync(OUT, { recursive: true });
  server = await serve(DIST, 0);
  base = `http://127.0.0.1:${server.address().port}/`;
  profile = mkdtempSync(join(tmpdir(), 'bezclip-chromium-'));
  // A fresh profile (--user-data-dir) each run: playwright passes it as userDataDir.
  browser = await chromium.launchPersistentContext(profile, {
    executablePath: '/usr/bin/chromium',
    headless: true,
    viewport: { width: 1400, height: 900 },
    acceptDownloads: true,
    args: [
      '--headless',
      '--no-sandbox',
      '--disable-gpu',
      '--disable-quic',
      '--no-first-run',
      '--disable-background-networking',
      '--disable-component-update',
      '--disable-sync',
      // WebGL without a GPU: the software rasterizer (for the 3D view).
      '--use-angle=swiftshader',
      '--enable-unsafe-swiftshader',
    ],
  });
});

after(async () => {
  await browser?.close();
  await new Promise((ok) => server?.close(ok));
  if (profile) rmSync(profile, { recursive: true, force: true });
});

/** A page on view `id`, collecting console errors and page errors. */
async function open(id) {
  const page = await browser.newPage();
  const context = page;
  const errors = [];
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(`console: ${m.text()}`);
  });
  page.on('pageerror', (e) => errors.push(`pageerror: ${e.message}`));
  page.on('requestfailed', (r) => errors.push(`request failed: ${r.url()}`));
  await page.goto(`${base}#${id}`);
  await page.waitForSelector('body[data-ready="true"]', { timeout: 20000 });
  await page.waitForFunction((v) => window.playground.view()?.id === v && window.playground.view().output() !== null, id);
  return { page, context, errors };
}

/** The FORMAT.md output with wall times removed (they differ run to run). */
function strip(out) {
  const o = structuredClone(out);
  for (const r of o.results) delete r.stats.micros;
  return o;
}

/** Runs the native command on a document; its parsed output. */
function native(doc, extra = []) {
  const dir = mkdtempSync(join(tmpdir(), 'bezclip-doc-'));
  const file = join(dir, 'scene.json');
  writeFileSync(file, JSON.stringify(doc));
  try {
    return JSON.parse(execFileSync(BEZCLIP, ['query', file, ...extra], { encoding: 'utf8', maxBuffer: 1 << 28 }));
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

/** Deep equality with numbers compared to `tol` (wasm and x86 libm may differ in the last bits). */
function assertClose(a, b, tol, path = '$') {
  if (typeof a === 'number' && typeof b === 'number') {
    assert.ok(Math.abs(a - b) <= tol * Math.max(1, Math.abs(b)), `${path}: ${a} vs ${b}`);
    return;
  }
  if (Array.isArray(a) || Array.isArray(b)) {
    assert.ok(Array.isArray(a) && Array.isArray(b) && a.length === b.length, `${path}: ${JSON.stringify(a)} vs ${JSON.stringify(b)}`);
    a.forEach((x, i) => assertClose(x, b[i], tol, `${path}[${i}]`));
    return;
  }
  if (a && b && typeof a === 'object' && typeof b === 'object') {
    assert.deepEqual(Object.keys(a).sort(), Object.keys(b).sort(), `${path}: keys`);
    for (const k of Object.keys(a)) assertClose(a[k], b[k], tol, `${path}.${k}`);
    return;
  }
  assert.equal(a, b, path);
}

/** The output shown on the page (the FORMAT.md text in #result). */
async function shown(page) {
  return JSON.parse(await page.textContent('#result'));
}

/** A PNG screenshot of the view's stage (or of `selector`), with content checks. */
async function screenshot(page, name, selector = '#stage') {
  const buf = await page.locator(selector).screenshot();
  writeFileSync(join(OUT, `${name}.png`), buf);
  const png = PNG.sync.read(buf);
  const colors = new Set();
  let notBackground = 0;
  const count = (pred) => {
    let n = 0;
    for (let i = 0; i < png.data.length; i += 4) if (pred(png.data[i], png.data[i + 1], png.data[i + 2])) n++;
    return n;
  };
  for (let i = 0; i < png.data.length; i += 4) {
    const [r, g, b] = [png.data[i], png.data[i + 1], png.data[i + 2]];
    colors.add((r << 16) | (g << 8) | b);
    if (Math.abs(r - 251) + Math.abs(g - 251) + Math.abs(b - 248) > 30) notBackground++;
  }
  /** Pixels matching `pred` within `r` pixels of (x, y) (image coordinates). */
  const around = (x, y, r, pred) => {
    let n = 0;
    for (let j = Math.max(0, Math.round(y - r)); j <= Math.min(png.height - 1, Math.round(y + r)); j++)
      for (let i = Math.max(0, Math.round(x - r)); i <= Math.min(png.width - 1, Math.round(x + r)); i++) {
        const k = 4 * (j * png.width + i);
        if (pred(png.data[k], png.data[k + 1], png.data[k + 2])) n++;
      }
    return n;
  };
  return { width: png.width, height: png.height, colors: colors.size, ink: notBackground / (png.width * png.height), count, around };
}

/** Where model point p appears in the screenshot of `selector` (3D views). */
async function pixelOf(page, p, selector = '#stage') {
  const box = await page.locator(selector).boundingBox();
  const q = await page.evaluate((p) => window.playground.view().toPage(p), p);
  return { x: q.x - box.x, y: q.y - box.y };
}

const RED = (r, g, b) => r > 150 && g < 90 && b < 90;
const SURFACE_BLUE = (r, g, b) => b > r + 25 && b > 120;

const near = (c, tol = 40) => (r, g, b) => Math.abs(r - c[0]) + Math.abs(g - c[1]) + Math.abs(b - c[2]) < tol;
const CURVE_BLUE = [0x1d, 0x4e, 0x89];

/** The objects of a 3D view where the core puts them (pixels at their projected places). */
async function checkPicture(page, id, shot) {
  const out = await shown(page);
  const res = (rid) => out.results.find((r) => r.id === rid);
  const tan = (r, g, b) => r > 120 && r > b + 30 && g > b;
  if (id !== 'teapot') assert.ok(shot.count(SURFACE_BLUE) > 5000, `${id}: no shaded surface`);
  if (id === 'fig6-swept') {
    const c = res('contact');
    assert.ok(c.hit, 'the swept ball hits the patch');
    // The red triangle sits at the ball center the core reports.
    const at = await pixelOf(page, c.center);
    assert.ok(shot.around(at.x, at.y, 12, RED) > 20, `no contact triangle at ${JSON.stringify(at)}`);
    // The ball at time s: its intersection curve (purple) where the core traced it.
    const curve = res('ball-curves').curves[0];
    assert.ok(curve, 'the ball at time s cuts the patch');
    const p = await pixelOf(page, curve.xyz[Math.floor(curve.xyz.length / 2)]);
    assert.ok(shot.around(p.x, p.y, 6, near([0x7a, 0x1f, 0xa2], 70)) > 0, `no intersection curve at ${JSON.stringify(p)}`);
  } else if (id === 'fig7-patches') {
    for (let i = 0; i < 4; i++) {
      const r = res(`gap${i}`);
      // The black closest-point segment: dark pixels a quarter of the way from the quadratic patch (above the bicubic one).
      const mid = r.closest.a.point.map((x, k) => 0.75 * x + 0.25 * r.closest.b.point[k]);
      const at = await pixelOf(page, mid);
      assert.ok(shot.around(at.x, at.y, 3, (r, g, b) => r + g + b < 150) > 0, `${id}: no segment ${i} at ${JSON.stringify(at)}`);
    }
    assert.ok(shot.count((r, g, b) => r > 120 && r > g + 30 && g > b + 20) > 300, `${id}: the orange quadratic patch is not drawn`);
  } else if (id === 'fig7-mesh' || id === 'teapot' || id === 'fig8-metaballs') {
    const curves = out.results.flatMap((r) => r.curves ?? []);
    assert.ok(curves.length > 0, `${id}: no intersection curve`);
    // Red at a point of the curve the core traced (the middle of the longest).
    const longest = curves.reduce((a, b) => (b.xyz.length > a.xyz.length ? b : a));
    const at = await pixelOf(page, longest.xyz[Math.floor(longest.xyz.length / 2)]);
    assert.ok(shot.around(at.x, at.y, 6, RED) > 0, `${id}: no red at the curve point ${JSON.stringify(at)}`);
    if (id === 'teapot') assert.ok(shot.count(tan) > 8000, `${id}: teapot not drawn`);
  }
  if (id === 'fig8-metaballs') {
    await page.waitForFunction(() => { const r = window.playground.view().state().raytraced; return r.side === 512 && r.current && r.overlays; });
    // The core's picture: the blob colour (its first palette colour) at each ball center, marching cubes beside it.
    const rt = await screenshot(page, `${id}-raytraced`, '#raytraced');
    const left = await screenshot(page, `${id}-marching-cubes`, 'canvas:not(#raytraced)');
    const orange = (r, g, b) => r > 90 && r > b + 40 && g > b + 10;
    const scene = await page.evaluate(() => window.playground.view().scene());
    for (const b of scene.shapes.blobs.balls) {
      const at = await pixelOf(page, b.center, 'canvas:not(#raytraced)');
      // Same camera (eye, target, 40° vertical, square) on both canvases.
      assert.ok(rt.around(at.x, at.y, 6, orange) > 20, `ray traced: no metaball at ${JSON.stringify(at)}`);
      assert.ok(left.around(at.x, at.y, 6, orange) > 20, `marching cubes: no metaball at ${JSON.stringify(at)}`);
    }
    assert.ok(rt.count(RED) > 30, 'ray traced: no intersection curve drawn by the core');
  }
  if (id === 'fig9-bounce') {
    const st = await page.evaluate(() => window.playground.view().state());
    assert.ok(st.bounces.contacts.length > 0, 'no contact');
    for (const c of st.bounces.contacts) {
      const at = await pixelOf(page, c.at);
      assert.ok(shot.around(at.x, at.y, 8, RED) > 5, `no contact mark at ${JSON.stringify(at)}`);
    }
    const dark = near(CURVE_BLUE, 60);
    const mid = st.bounces.trajectory[Math.floor(st.bounces.trajectory.length / 3)];
    const at = await pixelOf(page, mid.slice(1));
    assert.ok(shot.around(at.x, at.y, 4, dark) > 0, `no trajectory dot at ${JSON.stringify(at)}`);
  }
}

/** What `bezclip bounce` prints for a scene. */
function nativeBounce(doc) {
  const dir = mkdtempSync(join(tmpdir(), 'bezclip-doc-'));
  const file = join(dir, 'scene.json');
  writeFileSync(file, JSON.stringify(doc));
  try {
    return JSON.parse(execFileSync(BEZCLIP, ['bounce', file], { encoding: 'utf8', maxBuffer: 1 << 28 }));
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

test('every view loads without console errors, draws, and shows the core numbers', async () => {
  for (const id of VIEWS) {
    const { page, context, errors } = await open(id);
    const shot = await screenshot(page, id);
    assert.deepEqual(errors, [], `${id}: ${errors.join('\n')}`);
    assert.ok(shot.colors > 40, `${id}: only ${shot.colors} colours`);
    assert.ok(shot.ink > 0.02, `${id}: nearly blank (${shot.ink})`);
    if (id === 'spheres-patch') {
      // The shaded patch (light blue) and the red intersection curves.
      assert.ok(shot.count(SURFACE_BLUE) > 5000, `${id}: no shaded surface`);
      assert.ok(shot.count(RED) > 30, `${id}: no intersection curve drawn`);
      // Purple where the space curve pierces the patch (the core's points).
      const out = await shown(page);
      const pierce = out.results.find((r) => r.id === 'wire-pierces');
      assert.ok(pierce.points.length > 0, 'the curve pierces the patch');
      const purple = near([0x7a, 0x1f, 0xa2], 40);
      const seen = [];
      for (const p of pierce.points) {
        const at = await pixelOf(page, p.point);
        seen.push(shot.around(at.x, at.y, 5, purple));
      }
      assert.ok(seen.every((n) => n > 3), `pierce points not drawn: ${seen}`);
    } else if (NEW3D.includes(id)) {
      await checkPicture(page, id, shot);
    } else {
      assert.ok(shot.count(near(CURVE_BLUE)) > 300, `${id}: the curve is not drawn`);
    }
    const out = await shown(page);
    assertClose(strip(out), strip(native(await page.evaluate(() => window.playground.view().scene()))), 1e-9);
    const rows = await page.$$eval('#numbers tr', (trs) => trs.length);
    assert.ok(rows >= 4, `${id}: ${rows} rows of numbers`);
    await context.close();
  }
});

/** The answer a view shows: its query output (wall times removed), and figure 9's simulation. */
async function answer(page, id) {
  if (id === 'fig9-bounce') return await page.evaluate(() => window.playground.view().state().bounces);
  return strip(await shown(page));
}

test('dragging a handle changes the answer to what the core computes for the new geometry', async () => {
  const plan = {
    'fig5-point': 'q.at',
    'fig5-circles': 'circle.center',
    'fig5-metaballs': 'cubic.points[1]',
    'spheres-patch': 'probe.center',
    fig1: 'circle.center',
    'fig6-swept': 'sweep.path.points[2]',
    'fig7-patches': 'q1.move',
    'fig7-mesh': 'hemisphere.move',
    'fig8-metaballs': 'blobs.balls[1].center',
    'fig9-bounce': 'bounce.from',
    teapot: 'q.at',
  };
  for (const [id, handle] of Object.entries(plan)) {
    const { page, context, errors } = await open(id);
    const before = await answer(page, id);
    const sceneBefore = await page.evaluate(() => window.playground.view().scene());
    const h = (await page.evaluate(() => window.playground.view().handleScreen())).find((x) => x.name === handle);
    assert.ok(h, `${id}: no handle ${handle}`);
    await page.mouse.move(h.x, h.y);
    await page.mouse.down();
    for (let k = 1; k <= 10; k++) await page.mouse.move(h.x + 5 * k, h.y - 3 * k);
    await page.mouse.up();
    const after = await answer(page, id);
    const scene = await page.evaluate(() => window.playground.view().scene());
    assert.notDeepEqual(scene, sceneBefore, `${id}: the drag moved nothing`);
    assert.notDeepEqual(after, before, `${id}: the answer did not change`);
    // What the page shows is what the native command prints for the saved scene.
    const download = page.waitForEvent('download');
    await page.click('#save');
    const saved = JSON.parse(readFileSync(await (await download).path(), 'utf8'));
    assert.deepEqual(saved, scene);
    assertClose(strip(await shown(page)), strip(native(saved)), 1e-9);
    if (id === 'fig9-bounce') assertClose(after, nativeBounce(saved), 1e-9);
    // And the table shows the same distance the command prints (10 significant digits).
    const nat = native(saved);
    const d = nat.results.find((r) => typeof r.distance === 'number');
    if (d) {
      const text = await page.textContent('#numbers');
      assert.ok(text.includes(Number(d.distance).toPrecision(10)) || d.distance === 0, `${id}: distance ${d.distance} not shown`);
    }
    assert.deepEqual(errors, [], errors.join('\n'));
    await context.close();
  }
});

test('figure 1: the step button advances the clipping to the roots the query finds', async () => {
  const { page, context, errors } = await open('fig1');
  const s0 = await page.evaluate(() => window.playground.view().state());
  assert.equal(s0.step, 0);
  assert.ok(s0.steps > 3, `only ${s0.steps} steps`);
  const shot0 = await screenshot(page, 'fig1-step0');
  const widths = [];
  for (let k = 1; k <= 3; k++) {
    await page.click('#step');
    const s = await page.evaluate(() => window.playground.view().state());
    assert.equal(s.step, k);
    assert.match(await page.textContent('#step-label'), new RegExp(`step ${k} / ${s0.steps}`));
    widths.push(s.current.t1 - s.current.t0);
  }
  // Clipping narrows the piece it works on (or splits it).
  assert.ok(widths[2] < widths[0], `widths ${widths}`);
  const shot3 = await screenshot(page, 'fig1-step3');
  // The current piece's control polygon (orange) is drawn only once stepping starts.
  const orange = near([0xe0, 0x70, 0x00], 60);
  assert.ok(shot3.count(orange) > shot0.count(orange) + 50, `no piece highlighted: ${shot0.count(orange)} -> ${shot3.count(orange)}`);
  await page.click('#run-all');
  const end = await page.evaluate(() => window.playground.view().state());
  assert.equal(end.step, s0.steps);
  const out = await shown(page);
  const params = out.results[0].points.map((p) => p.param[0]);
  assert.equal(end.roots.length, params.length, `replay roots ${end.roots} vs query ${params}`);
  end.roots.forEach((r, i) => assert.ok(Math.abs(r - params[i]) < 1e-6, `${r} vs ${params[i]}`));
  // Each root is a crossing: |P(t) - c| = R there (P evaluated directly, not by clipping).
  const misses = await page.evaluate((roots) => {
    const v = window.playground.view();
    const doc = v.scene();
    const { center, radius } = doc.shapes.circle;
    return roots.map((t) => {
      const p = window.playground.core.sampleCurveBetween(doc, 'curve', t, t, 1);
      return Math.abs(Math.hypot(p[0] - center[0], p[1] - center[1]) - radius);
    });
  }, end.roots);
  for (const m of misses) assert.ok(m < 1e-8, `root off the circle by ${m}`);
  assert.deepEqual(errors, []);
  await context.close();
});

test('figure 9: the falling ball is played to the contact the core predicts, and stops there', async () => {
  const { page, context, errors } = await open('fig9-bounce');
  // A flatter launch from lower down (the sliders), then Play.
  for (const [label, v] of [['launch angle (°)', '30'], ['height', '1.6']]) {
    await page.evaluate(([label, v]) => {
      const input = document.querySelector(`input[data-label="${label}"]`);
      input.value = v;
      input.dispatchEvent(new Event('input'));
    }, [label, v]);
  }
  const scene = await page.evaluate(() => window.playground.view().scene());
  assert.equal(scene.bounce.elevation, 30);
  assert.equal(scene.bounce.from[2], 1.6);
  const nat = nativeBounce(scene);
  const st0 = await page.evaluate(() => window.playground.view().state());
  assertClose(st0.bounces, nat, 1e-9);
  assert.ok(nat.contacts.length >= 2, `only ${nat.contacts.length} contacts`);
  await page.click('#play');
  // Half way through the first flight the ball is in the air, on the core's trajectory.
  const t1 = nat.contacts[0].time;
  await page.waitForFunction((t) => window.playground.view().state().t > t / 2, t1);
  const mid = await page.evaluate(() => window.playground.view().state());
  assert.ok(mid.playing, 'not playing');
  assert.ok(mid.ball[2] > nat.contacts[0].center[2], `ball ${mid.ball} below the first contact`);
  await page.waitForFunction(() => !window.playground.view().state().playing, undefined, { timeout: 30000 });
  const end = await page.evaluate(() => window.playground.view().state());
  const last = nat.trajectory[nat.trajectory.length - 1];
  assert.ok(end.frames > 10, `only ${end.frames} animation frames`);
  assert.ok(Math.abs(end.t - last[0]) < 1e-12, `stopped at t = ${end.t}, the simulation ends at ${last[0]}`);
  // The ball stops where the core's last contact puts its center (the simulation stops there).
  assertClose(end.ball, last.slice(1), 1e-12);
  const lastContact = nat.contacts[nat.contacts.length - 1];
  if (nat.stop === 'max_bounces' || nat.stop === 'rest') assertClose(end.ball, lastContact.center, 1e-9);
  // The picture shows the ball there (blue at its projected center).
  const shot = await screenshot(page, 'fig9-bounce-end');
  const at = await pixelOf(page, end.ball);
  assert.ok(shot.around(at.x, at.y, 4, (r, g, b) => b > 100 && r < 100 && b > r + 50) > 5, `no ball at ${JSON.stringify(at)}`);
  assert.deepEqual(errors, [], errors.join('\n'));
  await context.close();
});

test('figure 8: 512 x 512 pictures of the shapes while dragging, with the answers once the scene holds still', async () => {
  const { page, context, errors } = await open('fig8-metaballs');
  await page.waitForFunction(() => { const r = window.playground.view().state().raytraced; return r.side === 512 && r.current && r.overlays; });
  const before = await page.evaluate(() => window.playground.view().state().raytraced);
  assert.ok(before.workers >= 1, 'the pool has workers');
  const h = (await page.evaluate(() => window.playground.view().handleScreen())).find((x) => x.name === 'blobs.balls[0].center');
  await page.mouse.move(h.x, h.y);
  await page.mouse.down();
  for (let k = 1; k <= 4; k++) await page.mouse.move(h.x - 6 * k, h.y + 2 * k);
  // The newest scene is drawn while the button is still down: shapes first (no answers drawn).
  await page.waitForFunction(() => window.playground.view().state().raytraced.current, undefined, { timeout: 30000 });
  const during = await page.evaluate(() => window.playground.view().state().raytraced);
  assert.equal(during.side, 512, 'full-size pictures while dragging');
  assert.ok(during.shapeFrames > before.shapeFrames, 'pictures of the shapes were drawn during the drag');
  await page.mouse.up();
  await page.waitForFunction(() => { const r = window.playground.view().state().raytraced; return r.side === 512 && r.current && r.overlays; }, undefined, { timeout: 30000 });
  // The picture is the core's render of the new scene: the moved ball is drawn where it now is.
  const scene = await page.evaluate(() => window.playground.view().scene());
  const rt = await screenshot(page, 'fig8-raytraced-after-drag', '#raytraced');
  const at = await pixelOf(page, scene.shapes.blobs.balls[0].center, 'canvas:not(#raytraced)');
  assert.ok(rt.around(at.x, at.y, 6, (r, g, b) => r > 90 && r > b + 40 && g > b + 10) > 20, `no metaball at ${JSON.stringify(at)}`);
  assert.ok(rt.count(RED) > 30, 'no intersection curve drawn by the core after the drag');
  // The workers' shares put together are the core's whole picture of the scene (one module, one thread).
  const same = await page.evaluate(async () => {
    const v = window.playground.view();
    const doc = { ...v.scene(), camera: { ...v.scene().camera, width: 512, height: 512 } };
    const whole = window.playground.core.render(doc);
    const { rgb } = await window.playground.core.renderAsync(doc);
    return whole.length === rgb.length && whole.every((x, i) => x === rgb[i]);
  });
  assert.ok(same, 'the pool\'s picture differs from the core\'s render');
  assertClose(strip(await shown(page)), strip(native(scene)), 1e-9);
  assert.deepEqual(errors, [], errors.join('\n'));
  await context.close();
});

test('a saved scene loads back identically', async () => {
  for (const id of VIEWS) {
    const { page, context, errors } = await open(id);
    const scene = await page.evaluate(() => window.playground.view().scene());
    const out = strip(await shown(page));
    const download = page.waitForEvent('download');
    await page.click('#save');
    const file = await (await download).path();
    // Change the scene (drag the first handle), then load the saved file.
    const h = (await page.evaluate(() => window.playground.view().handleScreen()))[0];
    await page.mouse.move(h.x, h.y);
    await page.mouse.down();
    await page.mouse.move(h.x + 40, h.y + 30, { steps: 5 });
    await page.mouse.up();
    assert.notDeepEqual(await page.evaluate(() => window.playground.view().scene()), scene, `${id}: drag changed nothing`);
    await page.setInputFiles('#load', file);
    await page.waitForFunction((s) => JSON.stringify(window.playground.view().scene()) === s, JSON.stringify(scene));
    assert.deepEqual(await page.evaluate(() => window.playground.view().scene()), scene);
    assert.deepEqual(strip(await shown(page)), out);
    // A bad document is refused with the place named, and the scene is kept.
    const bad = structuredClone(scene);
    const firstCurve = Object.keys(bad.shapes).find((k) => bad.shapes[k].weights) ?? null;
    if (firstCurve) {
      bad.shapes[firstCurve].weights[0] = -1;
      const badFile = join(mkdtempSync(join(tmpdir(), 'bezclip-bad-')), 'bad.json');
      writeFileSync(badFile, JSON.stringify(bad));
      await page.setInputFiles('#load', badFile);
      await page.waitForFunction(() => document.getElementById('errors').textContent.length > 0);
      assert.match(await page.textContent('#errors'), new RegExp(`shapes\\.${firstCurve}\\.weights\\[0\\]`));
      assert.deepEqual(await page.evaluate(() => window.playground.view().scene()), scene);
    }
    assert.deepEqual(errors, [], `${id}: ${errors.join('\n')}`);
    await context.close();
  }
});

/**
 * A real drag of handle `name` with the mouse for 3 s (a move every 16 ms): mouse moves the page takes a second
 * (each waits for the page to handle it and draw, its 3D canvas included) and, in figure 8, the ray-traced
 * pictures it paints a second, of the shapes or with the answers (the page's thread answering the queries on every
 * move, the workers sharing the pictures).
 */
async function realDrag(page, name) {
  const fig8 = await page.evaluate(() => window.playground.view().id === 'fig8-metaballs');
  const painted = () => { const r = window.playground.view().state().raytraced; return r.shapeFrames + r.answerFrames; };
  if (fig8) await page.waitForFunction(() => { const r = window.playground.view().state().raytraced; return r.current && r.overlays; }, undefined, { timeout: 30000 });
  const h = (await page.evaluate(() => window.playground.view().handleScreen())).find((x) => x.name === name);
  assert.ok(h, `no handle ${name}`);
  const start = await page.evaluate(() => structuredClone(window.playground.view().scene().shapes));
  const before = fig8 ? await page.evaluate(painted) : 0;
  await page.mouse.move(h.x, h.y);
  await page.mouse.down();
  const t0 = Date.now();
  let moves = 0;
  while (Date.now() - t0 < 3000) {
    moves++;
    await page.mouse.move(h.x + 25 * Math.sin(moves / 12), h.y + 12 * (1 - Math.cos(moves / 12)));
    await page.waitForTimeout(16);
  }
  const secs = (Date.now() - t0) / 1000;
  const after = fig8 ? await page.evaluate(painted) : 0;
  await page.mouse.up();
  const end = await page.evaluate(() => window.playground.view().scene().shapes);
  // The dragged shape is the one that changed.
  const moved = Object.keys(end).filter((k) => JSON.stringify(end[k]) !== JSON.stringify(start[k]));
  return { pictures_per_s: (after - before) / secs, moves_per_s: moves / secs, moved };
}

test('speed: query work per frame of each view, in the browser and natively; figure 8 ray traced', async () => {
  const rows = [];
  for (const id of [...FIG5, ...NEW3D]) {
    const { page, context } = await open(id);
    // Slow views get fewer frames (about 2 s of frames, 5 to 500) and fewer repeats.
    const { ms, frames, out, wasmMicros, repeat } = await page.evaluate(() => {
      const v = window.playground.view();
      const t = performance.now();
      v.queryFrame();
      const one = performance.now() - t;
      const frames = Math.max(5, Math.min(500, Math.round(2000 / Math.max(one, 1e-3))));
      for (let i = 0; i < Math.min(50, frames / 10); i++) v.queryFrame();
      let out = null;
      const t0 = performance.now();
      for (let i = 0; i < frames; i++) out = v.queryFrame().out;
      const ms = (performance.now() - t0) / frames;
      // The queries alone, timed inside the module as the command times them (median).
      const repeat = one > 20 ? 5 : 101;
      const rep = window.playground.core.runRepeat(v.scene(), repeat);
      return { ms, frames, out, wasmMicros: rep.results.reduce((s, r) => s + r.stats.micros, 0), repeat };
    });
    const scene = await page.evaluate(() => window.playground.view().scene());
    const nat = native(scene, ['--repeat', String(repeat)]);
    // The timed frames answer what the native command answers.
    assertClose(strip(out), strip(nat), 1e-9);
    const nativeMicros = nat.results.reduce((s, r) => s + r.stats.micros, 0);
    const row = { view: id, queries: out.results.length, frames, repeat, browser_ms_per_frame: ms, wasm_us_sum_of_medians: wasmMicros, native_us_sum_of_medians: nativeMicros };
    if (id === 'fig8-metaballs') {
      // The core ray tracing the scene (metaballs, patch, overlays of the answers) at 512², on the page's thread and in the pool.
      row.raytrace = await page.evaluate(async () => {
        const doc = window.playground.view().scene();
        const sized = (d, side) => ({ ...d, camera: { ...d.camera, width: side, height: side } });
        const noQueries = { ...doc, queries: [] };
        // On the page's thread, one module.
        const time = (d, n) => {
          window.playground.core.render(d);
          const t0 = performance.now();
          for (let i = 0; i < n; i++) window.playground.core.render(d);
          return (performance.now() - t0) / n;
        };
        // In the pool of workers, as the view draws it (send to the last share back, and the rows put together).
        // Each worker keeps every shape's hits and casts again only what changed: each picture here follows
        // a change made by `change(d, i)` (the camera: every shape; a ball: the metaballs; a control point: the patch).
        const pooled = async (base, change, n) => {
          await window.playground.core.renderAsync(change(base, -1));
          const t0 = performance.now();
          let workers = 0;
          for (let i = 0; i < n; i++) workers = (await window.playground.core.renderAsync(change(base, i))).workers;
          return { ms: (performance.now() - t0) / n, workers };
        };
        const nudge = (x, i) => x + 1e-3 * ((i % 2) + 1);
        const moveCamera = (d, i) => ({ ...d, camera: { ...d.camera, eye: d.camera.eye.map((x, k) => (k === 0 ? nudge(x, i) : x)) } });
        const moveBall = (d, i) => {
          const e = structuredClone(d);
          e.shapes.blobs.balls[0].center[0] = nudge(e.shapes.blobs.balls[0].center[0], i);
          return e;
        };
        const movePoint = (d, i) => {
          const e = structuredClone(d);
          e.shapes.patch.points[1][1][2] = nudge(e.shapes.patch.points[1][1][2], i);
          return e;
        };
        // A whole drag frame on the page's thread: queries, marching cubes, three.js (the pictures are the workers').
        const v = window.playground.view();
        v.update();
        const t0 = performance.now();
        for (let i = 0; i < 5; i++) v.update();
        const drag_frame_ms = (performance.now() - t0) / 5;
        // The view's own pictures of those frames done (its answers picture comes 150 ms after the last change).
        await new Promise((r) => setTimeout(r, 200));
        for (let k = 0; k < 600; k++) {
          const st = v.state().raytraced;
          if (st.current && st.overlays) break;
          await new Promise((r) => setTimeout(r, 50));
        }
        const full = await pooled(sized(noQueries, 512), moveCamera, 6);
        const ball = await pooled(sized(noQueries, 512), moveBall, 10);
        const point = await pooled(sized(noQueries, 512), movePoint, 6);
        const answers = await pooled(sized(doc, 512), moveCamera, 4);
        return {
          ms_512: time(sized(doc, 512), 3),
          ms_512_no_overlays: time(sized(noQueries, 512), 3),
          pool_512_ms: answers.ms,
          pool_512_no_overlays_ms: full.ms,
          pool_512_ball_drag_ms: ball.ms,
          pool_512_patch_drag_ms: point.ms,
          workers: full.workers,
          drag_frame_ms,
        };
      });
    }
    if (id === 'fig8-metaballs') {
      const ball = await realDrag(page, 'blobs.balls[0].center');
      const point = await realDrag(page, 'patch.points[2][1]');
      assert.deepEqual(ball.moved, ['blobs'], 'the ball drag moved the metaballs only');
      assert.deepEqual(point.moved, ['patch'], 'the control point drag moved the patch only');
      row.raytrace.drag = { ball, point };
    }
    if (id === 'teapot') row.drag = await realDrag(page, 'q.at');
    if (id === 'fig9-bounce') {
      const nb = nativeBounce(scene);
      assertClose(await page.evaluate(() => window.playground.view().state().bounces), nb, 1e-9);
      // The simulation natively: `bezclip bounce` wall time, process start included (median of 5).
      const walls = [];
      for (let i = 0; i < 5; i++) {
        const t0 = process.hrtime.bigint();
        nativeBounce(scene);
        walls.push(Number(process.hrtime.bigint() - t0) / 1e6);
      }
      row.native_bounce_wall_ms = walls.sort((a, b) => a - b)[2];
    }
    rows.push(row);
    await context.close();
  }
  const wasm = readdirSync(join(DIST, 'assets')).filter((f) => f.endsWith('.wasm'));
  const js = readdirSync(join(DIST, 'assets')).filter((f) => f.endsWith('.js'));
  const size = (fs) => fs.reduce((s, f) => s + statSync(join(DIST, 'assets', f)).size, 0);
  const report = { frames: rows, wasm_bytes: size(wasm), js_bytes: size(js) };
  writeFileSync(join(OUT, 'bench.json'), JSON.stringify(report, null, 2) + '\n');
  console.log('| view | queries | frames | browser ms / frame | repeats | wasm µs (sum of query medians) | native µs (sum of query medians) |');
  for (const r of rows)
    console.log(`| ${r.view} | ${r.queries} | ${r.frames} | ${r.browser_ms_per_frame.toFixed(3)} | ${r.repeat} | ${r.wasm_us_sum_of_medians.toFixed(0)} | ${r.native_us_sum_of_medians.toFixed(1)} |`);
  const rt = rows.find((r) => r.raytrace)?.raytrace;
  const fb = rows.find((r) => r.native_bounce_wall_ms);
  if (fb) console.log(`fig9 native bezclip bounce on the same scene: ${fb.native_bounce_wall_ms.toFixed(1)} ms wall (process start included)`);
  if (rt)
    console.log(
      `fig8 ray traced by the core in wasm, 512x512: on the page's thread ${rt.ms_512.toFixed(1)} ms (${rt.ms_512_no_overlays.toFixed(1)} ms without overlays); ` +
        `in the pool of ${rt.workers} workers, shapes only: ${rt.pool_512_no_overlays_ms.toFixed(1)} ms after a camera move (every shape cast), ` +
        `${rt.pool_512_ball_drag_ms.toFixed(1)} ms after a ball moved (${(1000 / rt.pool_512_ball_drag_ms).toFixed(1)} pictures a second), ` +
        `${rt.pool_512_patch_drag_ms.toFixed(1)} ms after a control point moved (${(1000 / rt.pool_512_patch_drag_ms).toFixed(1)} a second); ` +
        `with the answers ${rt.pool_512_ms.toFixed(1)} ms after a camera move; page's drag frame ${rt.drag_frame_ms.toFixed(1)} ms; ` +
        `real mouse drags: ${rt.drag.ball.pictures_per_s.toFixed(1)} pictures a second dragging a ball, ${rt.drag.point.pictures_per_s.toFixed(1)} dragging a control point ` +
        `(${rt.drag.ball.moves_per_s.toFixed(1)} and ${rt.drag.point.moves_per_s.toFixed(1)} mouse moves a second)`,
    );
  const tp = rows.find((r) => r.view === 'teapot')?.drag;
  if (tp) console.log(`teapot, a real drag of its point: ${tp.moves_per_s.toFixed(1)} mouse moves a second (its queries take ${rows.find((r) => r.view === 'teapot').browser_ms_per_frame.toFixed(1)} ms a frame)`);
  console.log(`wasm module ${report.wasm_bytes} bytes, page JS ${report.js_bytes} bytes`);
  // The speed itself is recorded in BENCHMARKS.md, not asserted here.
});
