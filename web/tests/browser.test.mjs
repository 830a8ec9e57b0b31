// The browser demo in a real browser: Debian's Chromium (WebGL2 on SwiftShader) driven by
// playwright-core, against the page make web builds, served on loopback by web/serve.mjs.
//   node --test web/tests/browser.test.mjs      (PHSTUDIO_WEB=DIR: another build folder)
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import { spawnSync } from 'node:child_process';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { serve } from '../serve.mjs';
import { decodePng } from './png.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const WEB = path.resolve(process.env.PHSTUDIO_WEB || path.join(here, '../../build/web'));
const SCENES = path.join(here, '../../assets/scenes');
const CHROMIUM_ARGS = ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-background-networking',
  '--disable-component-update', '--disable-sync', '--no-first-run'];

let server, browser, base;

before(async () => {
  if (!fs.existsSync(path.join(WEB, 'index.html'))) throw new Error(`${WEB}/index.html is missing: make web builds it`);
  server = await serve(WEB);
  base = `http://127.0.0.1:${server.address().port}/`;
  browser = await chromium.launch({ executablePath: process.env.CHROMIUM || '/usr/bin/chromium', args: CHROMIUM_ARGS });
});

after(async () => {
  await browser?.close();
  server?.close();
});

// A fresh page on `hash`, with every console error and uncaught exception collected.
// init: a script run in the page before its own (addInitScript), e.g. a browser without MediaRecorder.
async function open(hash = '', options = {}, init = null) {
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 }, acceptDownloads: true, ...options });
  if (init) await context.addInitScript(init);
  const page = await context.newPage();
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(`console.error: ${m.text()}`); });
  page.on('pageerror', (e) => errors.push(`uncaught: ${e.message}`));
  await page.goto(base + hash);
  await page.waitForFunction(() => window.phstudio, null, { timeout: 90000 });
  await frames(page, 3);
  return { context, page, errors };
}

// Waits for n of the studio's frames (its main loop runs on requestAnimationFrame).
async function frames(page, n) {
  await page.evaluate((n) => new Promise((done) => {
    let k = 0;
    const f = () => (++k >= n ? done() : requestAnimationFrame(f));
    requestAnimationFrame(f);
  }), n);
}

const state = async (page) => JSON.parse(await page.evaluate(() => window.phstudio.state()));
const dist = (a, b) => Math.hypot(...a.map((v, i) => v - b[i]));

// phstudio.screenshot (F12's): the frame drawn again, downloaded as phstudio.png, decoded.
async function screenshotPng(page, scale = 1) {
  const [download] = await Promise.all([page.waitForEvent('download'), page.evaluate((k) => window.phstudio.screenshot({ scale: k }), scale)]);
  return decodePng(fs.readFileSync(await download.path()));
}

// The pixels of the rectangle [x, y, w, h] whose RGBA differ between two decoded PNGs.
function differing(a, b, [x0, y0, w, h]) {
  let n = 0;
  for (let y = y0; y < y0 + h; ++y)
    for (let x = x0; x < x0 + w; ++x) {
      const p = a.pixel(x, y), q = b.pixel(x, y);
      n += p[0] !== q[0] || p[1] !== q[1] || p[2] !== q[2] || p[3] !== q[3];
    }
  return n;
}

// A left-button drag from `from` by `by` (CSS pixels), a frame between events as a hand would give.
async function drag(page, from, by, steps = 12) {
  await page.mouse.move(from[0], from[1]);
  await frames(page, 2);
  await page.mouse.down();
  await frames(page, 2);
  for (let i = 1; i <= steps; ++i) {
    await page.mouse.move(from[0] + (by[0] * i) / steps, from[1] + (by[1] * i) / steps);
    await frames(page, 1);
  }
  await page.mouse.up();
  await frames(page, 2);
}

// The tip's drag (the IKM): the curve changes, its length stays L to 1e-9, and the tip lands under
// the cursor (the drag moves it in the view plane).
// The drag goes a third of the way towards the base and sideways, so the chord stays shorter than L.
function inward(s) {
  const [b, t] = [s.screen.gl_polygon[0], s.screen.gl_polygon[5]];
  const d = [b[0] - t[0], b[1] - t[1]], n = Math.hypot(...d);
  return [d[0] / 3 + (20 * -d[1]) / n, d[1] / 3 + (20 * d[0]) / n];
}

async function checkTipDrag(page) {
  const s0 = await state(page);
  const from = s0.screen.gl_polygon[5], by = inward(s0);
  await drag(page, from, by);
  const s1 = await state(page);
  assert.equal(s1.message, s0.message, `the drag left a message: ${s1.message}`);
  const moved = Math.max(...s1.control_points.map((p, i) => dist(p, s0.control_points[i])));
  assert.ok(moved > 0.01, `the curve did not change (control points moved ${moved} m)`);
  assert.ok(Math.abs(s1.length - s1.prescribed_length) <= 1e-9, `length ${s1.length} != L ${s1.prescribed_length}`);
  assert.equal(s1.prescribed_length, s0.prescribed_length);
  const tip = s1.screen.gl_polygon[5], want = [from[0] + by[0], from[1] + by[1]];
  assert.ok(dist(tip, want) < 3, `the tip is at ${tip}, the cursor at ${want}`);
  return s1;
}

test('the page loads with no console errors and draws the scene', async () => {
  const { context, page, errors } = await open();
  const s = await state(page);
  assert.equal(s.platform, 'web');
  assert.deepEqual(s.canvas, [1280, 800]);
  for (const k of ['length', 'prescribed_length', 'control_points', 'energy', 'scene']) assert.ok(k in s, `state() has no ${k}`);
  assert.equal(s.control_points.length, 8);  // the septic's Bezier points [3.26]
  assert.ok(Math.abs(s.length - s.prescribed_length) <= 1e-9);
  // the canvas is not blank: the 3D view has a spread of colours, and the target is green at its pixel
  const png = decodePng(await page.screenshot());
  const [vx, vy, vw, vh] = s.screen.viewport.map(Math.round);
  const colours = new Set();
  for (let y = vy; y < vy + vh; y += 4) for (let x = vx; x < vx + vw; x += 4) colours.add(png.pixel(x, y).slice(0, 3).join());
  assert.ok(colours.size > 50, `the view shows ${colours.size} colours`);
  const [r, g, b] = png.pixel(Math.round(s.screen.target[0]), Math.round(s.screen.target[1]));
  assert.ok(g > r + 40 && g > b + 40, `the target's pixel is rgb(${r}, ${g}, ${b}), not green`);
  // the panels are drawn too (ImGui's grey title bars left of the view)
  assert.notDeepEqual(png.pixel(20, 40).slice(0, 3), png.pixel(vx + 5, vy + vh - 5).slice(0, 3));
  assert.deepEqual(errors, []);
  await context.close();
});

test('a mouse drag on a GL point reshapes the curve and keeps its length L', async () => {
  const { context, page, errors } = await open();
  await checkTipDrag(page);
  // an interior point of the planner's arm (a septic off the folds of the GL map, docs/gl.md) moves
  // too, inextensibly
  await page.evaluate(() => window.phstudio.script([{ action: 'reset' }, { action: 'play', steps: 150 }]));
  await frames(page, 3);
  const s0 = await state(page);
  await drag(page, s0.screen.gl_polygon[3], [0, -12]);
  const s1 = await state(page);
  const moved = dist(s1.gl_polygon[3], s0.gl_polygon[3]);
  assert.ok(moved > 1e-3, `r_3 moved ${moved} m (${s1.message})`);
  assert.ok(Math.abs(s1.length - s1.prescribed_length) <= 1e-9, `length ${s1.length} != L ${s1.prescribed_length}`);
  assert.deepEqual(errors, []);
  await context.close();
});

test('at device pixel ratio 2 the canvas is drawn at twice the pixels and drags land where they point', async () => {
  const { context, page, errors } = await open('', { deviceScaleFactor: 2 });
  const s = await state(page);
  assert.equal(s.device_pixel_ratio, 2);
  assert.deepEqual(s.canvas, [2560, 1600]);
  await checkTipDrag(page);
  assert.deepEqual(errors, []);
  await context.close();
});

test('the canvas follows the window size', async () => {
  const { context, page, errors } = await open();
  await page.setViewportSize({ width: 900, height: 640 });
  await frames(page, 3);
  const s = await state(page);
  assert.deepEqual(s.canvas, [900, 640]);
  assert.ok(s.screen.viewport[2] > 100 && s.screen.viewport[2] < 900, `viewport ${s.screen.viewport}`);
  assert.deepEqual(errors, []);
  await context.close();
});

test('a one-finger touch drag moves the tip like the mouse', async () => {
  const { context, page, errors } = await open('', { hasTouch: true });
  const cdp = await context.newCDPSession(page);
  const s0 = await state(page);
  const from = s0.screen.gl_polygon[5], by = inward(s0);
  const touch = (type, p) => cdp.send('Input.dispatchTouchEvent', { type, touchPoints: p ? [{ x: p[0], y: p[1] }] : [] });
  await touch('touchStart', from);
  await frames(page, 2);
  for (let i = 1; i <= 10; ++i) {
    await touch('touchMove', [from[0] + (by[0] * i) / 10, from[1] + (by[1] * i) / 10]);
    await frames(page, 1);
  }
  await touch('touchEnd');
  await frames(page, 2);
  const s1 = await state(page);
  const tip = s1.screen.gl_polygon[5];
  assert.ok(dist(tip, [from[0] + by[0], from[1] + by[1]]) < 3, `the tip is at ${tip}, the finger at ${[from[0] + by[0], from[1] + by[1]]} (${s1.message})`);
  assert.ok(Math.abs(s1.length - s1.prescribed_length) <= 1e-9);
  assert.deepEqual(errors, []);
  await context.close();
});

test('Space plays the planner: the base moves towards the target, Space pauses it', async () => {
  const { context, page, errors } = await open();
  const s0 = await state(page);
  await page.focus('#canvas');
  await page.keyboard.press('Space');
  await page.waitForFunction(() => JSON.parse(window.phstudio.state()).planner.step >= 20, null, { timeout: 60000 });
  await page.keyboard.press('Space');
  await frames(page, 2);
  const s1 = await state(page);
  assert.equal(s1.planner.playing, false);
  const step = s1.planner.step;
  await frames(page, 5);
  assert.equal((await state(page)).planner.step, step, 'the planner went on after the pause');
  const target = s0.scene.target.point;
  assert.ok(dist(s1.planner.base, s0.planner.base) > 0.01, `the base did not move: ${s1.planner.base}`);
  assert.ok(dist(s1.planner.base, target) < dist(s0.planner.base, target), 'the base moved away from the target');
  assert.ok(Math.abs(s1.length - s1.prescribed_length) <= 1e-9);
  assert.deepEqual(errors, []);
  await context.close();
});

test('every preset opens from its #preset= link, and a link on an open page switches the scene', async () => {
  const names = fs.readdirSync(SCENES).filter((f) => f.endsWith('.json')).map((f) => f.slice(0, -5)).sort();
  assert.ok(names.length >= 5);
  for (const name of names) {
    const { context, page, errors } = await open(`#preset=${name}`);
    const want = JSON.parse(fs.readFileSync(path.join(SCENES, `${name}.json`), 'utf8'));
    const s = await state(page);
    assert.equal(s.scene.name, want.name, name);
    assert.deepEqual(s.scene.target.point, want.target.point, name);
    assert.ok(Math.abs(s.length - want.robot.length) <= 1e-9, `${name}: length ${s.length}`);
    // framed on what matters (issue 20): the arm at least 100 px long, the target in the view
    assert.ok(armPx(s) >= 100, `${name}: the arm is ${armPx(s)} px long`);
    assert.ok(inView(s, s.screen.target), `${name}: the target at ${s.screen.target} is outside the view ${s.screen.viewport}`);
    assert.deepEqual(await page.evaluate(() => window.phstudio.presets()), names);
    if (name === names[0]) {
      await page.evaluate(() => { location.hash = '#preset=finger_one'; });
      await page.waitForFunction(() => JSON.parse(window.phstudio.state()).message.startsWith('opened'), null, { timeout: 10000 });
      const f = JSON.parse(fs.readFileSync(path.join(SCENES, 'finger_one.json'), 'utf8'));
      assert.equal((await state(page)).scene.name, f.name);
    }
    assert.deepEqual(errors, [], name);
    await context.close();
  }
});

test('an unknown #preset= opens the default scene and says which presets there are', async () => {
  const { context, page, errors } = await open('#preset=../../etc/passwd');
  const s = await state(page);
  assert.match(s.message, /no preset named '\.\.\/\.\.\/etc\/passwd' \(presets: .*three_obstacles/);
  const def = JSON.parse(fs.readFileSync(path.join(SCENES, 'three_obstacles.json'), 'utf8'));
  assert.equal(s.scene.name, def.name);
  assert.deepEqual(errors, []);
  await context.close();
});

test('loadScene takes a scene, refuses a bad one with its reason and keeps the current one', async () => {
  const { context, page, errors } = await open();
  const scene = (await state(page)).scene;
  scene.target.point = [1.2, 0.1, 0.4];
  scene.name = 'moved target';
  await page.evaluate((sc) => window.phstudio.loadScene(sc), scene);
  let s = await state(page);
  assert.deepEqual(s.scene.target.point, [1.2, 0.1, 0.4]);
  assert.equal(s.scene.name, 'moved target');
  const bad = [['{"version": 1, "robot": ', /scene\.json.*(end of input|unexpected)/i],
    [JSON.stringify({ ...scene, robot: { ...scene.robot, length: -1 } }), /robot\.length/],
    [JSON.stringify({ ...scene, target: { point: [1, 'x', 0] } }), /target\.point/]];
  for (const [text, reason] of bad) {
    const why = await page.evaluate((t) => { try { window.phstudio.loadScene(t); return ''; } catch (e) { return e.message; } }, text);
    assert.match(why, reason);
    s = await state(page);
    assert.equal(s.scene.name, 'moved target', 'a refused scene replaced the current one');
  }
  assert.deepEqual(errors, []);
  await context.close();
});

test('Ctrl+S downloads the scene as JSON; the file picker loads one', async () => {
  const { context, page, errors } = await open();
  await page.focus('#canvas');
  const [download] = await Promise.all([page.waitForEvent('download'), page.keyboard.press('Control+s')]);
  assert.equal(download.suggestedFilename(), 'three_obstacles.json');
  const saved = JSON.parse(fs.readFileSync(await download.path(), 'utf8'));
  assert.deepEqual(saved, (await state(page)).scene);
  saved.name = 'from a file';
  saved.target.point = [1.0, -0.2, 0.3];
  await page.setInputFiles('#phstudio-file', { name: 'mine.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(saved)) });
  await page.waitForFunction(() => JSON.parse(window.phstudio.state()).scene.name === 'from a file', null, { timeout: 10000 });
  assert.match((await state(page)).message, /opened mine\.json/);
  assert.deepEqual(errors, []);
  await context.close();
});

test('script() runs the studio script actions and names the one that fails', async () => {
  const { context, page, errors } = await open();
  await page.evaluate(() => window.phstudio.script([{ action: 'play', steps: 30 }, { action: 'overlay', name: 'ghosts', on: true }]));
  assert.equal((await state(page)).planner.step, 30);
  const why = await page.evaluate(() => { try { window.phstudio.script([{ action: 'step' }, { action: 'screenshot', file: 'x.png' }]); return ''; } catch (e) { return e.message; } });
  assert.match(why, /script\[1\] \(screenshot\): not available in a browser/);
  assert.deepEqual(errors, []);
  await context.close();
});

// ------------------------------------------------------------------ hostile input, found in review ----

test('text that is not ASCII, and malformed links, never break state()', async () => {
  const { context, page, errors } = await open('#preset=100%');  // a malformed percent-escape
  let s = await state(page);
  assert.match(s.message, /no preset named '100%'/);
  const def = JSON.parse(fs.readFileSync(path.join(SCENES, 'three_obstacles.json'), 'utf8'));
  assert.equal(s.scene.name, def.name);
  const why = await page.evaluate(() => { try { window.phstudio.openPreset('a' + 'é'.repeat(40)); return ''; } catch (e) { return e.message; } });
  assert.match(why, /^no preset named 'aé+\.\.\.'/);
  s = await state(page);  // the message was cut inside the name: still valid JSON, still a string
  assert.match(s.message, /^no preset named/);
  await page.setInputFiles('#phstudio-file', { name: 'photo.png', mimeType: 'image/png', buffer: Buffer.from([0x89, 0x50, 0x4e, 0x47, 0xc3, 0xa9, 0xff, 0xfe, 0x00, 0x01]) });
  await page.waitForFunction(() => /photo\.png/.test(JSON.parse(window.phstudio.state()).message), null, { timeout: 10000 });
  assert.equal((await state(page)).scene.name, def.name);
  await page.evaluate(() => { location.hash = '#preset=%zz'; });
  await frames(page, 3);
  assert.match((await state(page)).message, /no preset named '%zz'/);
  assert.deepEqual(errors, []);
  await context.close();
});

test('loadScene and script refuse bad arguments by name, and a failing script changes nothing', async () => {
  const { context, page, errors } = await open();
  const attempt = (f, ...args) => page.evaluate(([f, args]) => { try { window.phstudio[f](...args); return ''; } catch (e) { return e.message; } }, [f, args]);
  const scene = (await state(page)).scene;
  assert.match(await attempt('loadScene', {}, 'opened y'), /opened y: version: is required/);  // a name is not a verdict
  assert.equal(await page.evaluate(() => { try { window.phstudio.loadScene(undefined); return ''; } catch (e) { return e.message; } }),
    'loadScene: needs JSON text or an object, got undefined');
  assert.equal(await page.evaluate((sc) => { sc.target.point[0] = NaN; try { window.phstudio.loadScene(sc); return ''; } catch (e) { return e.message; } }, scene),
    'target.point[0]: must be a finite number, got NaN');
  assert.equal(await page.evaluate((sc) => { sc.robot.length = Infinity; try { window.phstudio.loadScene(sc); return ''; } catch (e) { return e.message; } }, scene),
    'robot.length: must be a finite number, got Infinity');
  const before = await state(page);
  const why = await attempt('script', [{ action: 'target', to: [0.5, 0.5, 0.5] }, { action: 'delete_obstacle', index: 99 }]);
  assert.match(why, /^script\[1\] \(delete_obstacle\): .*\(nothing of the script was applied\)$/);
  const after = await state(page);
  assert.deepEqual(after.scene, before.scene);
  assert.match(after.message, /script\[1\]/);  // said in the status bar too
  assert.deepEqual(errors, []);
  await context.close();
});

test('quick key taps are all seen, one step each', async () => {
  const { context, page, errors } = await open();
  await page.focus('#canvas');
  for (let i = 0; i < 10; ++i) await page.keyboard.press('n');
  // the taps queue up and are handed over one change per frame: ten steps, then no more
  await page.waitForFunction(() => JSON.parse(window.phstudio.state()).planner.step >= 10, null, { timeout: 20000 });
  await frames(page, 10);
  assert.equal((await state(page)).planner.step, 10);
  assert.deepEqual(errors, []);
  await context.close();
});

test('a drag released outside the window ends there', async () => {
  const { context, page, errors } = await open();
  const s0 = await state(page);
  const [tx, ty] = s0.screen.target;
  await page.mouse.move(tx, ty);
  await frames(page, 2);
  await page.mouse.down();
  await frames(page, 2);
  for (let i = 1; i <= 8; ++i) {
    await page.mouse.move(tx, ty + (900 - ty) * i / 8);  // below the 800 px window
    await frames(page, 1);
  }
  await page.mouse.up();
  await frames(page, 2);
  const released = (await state(page)).scene.target.point;
  await page.mouse.move(tx - 100, ty - 100);  // no button: the target must stay
  await frames(page, 4);
  assert.deepEqual((await state(page)).scene.target.point, released);
  assert.deepEqual(errors, []);
  await context.close();
});

test('after undo past an opened preset, Ctrl+S names the download after the scene shown', async () => {
  const { context, page, errors } = await open();
  await page.evaluate(() => window.phstudio.openPreset('finger_two'));
  await page.focus('#canvas');
  await page.keyboard.press('Control+z');
  await frames(page, 3);
  const [download] = await Promise.all([page.waitForEvent('download'), page.keyboard.press('Control+s')]);
  assert.equal(download.suggestedFilename(), 'three_obstacles.json');
  assert.deepEqual(errors, []);
  await context.close();
});

test('on a phone the 3D view takes the whole width and shows the arm and the target', async () => {
  const { context, page, errors } = await open('', { viewport: { width: 390, height: 844 }, deviceScaleFactor: 3, isMobile: true, hasTouch: true });
  const s = await state(page);
  assert.deepEqual(s.canvas, [1170, 2532]);
  const [vx, vy, vw, vh] = s.screen.viewport;
  assert.equal(vx, 0);
  assert.equal(vw, 390);
  const inside = ([x, y]) => x > vx && x < vx + vw && y > vy && y < vy + vh;
  assert.ok(inside(s.screen.target), `the target at ${s.screen.target} is outside the view ${s.screen.viewport}`);
  for (const p of s.screen.gl_polygon) assert.ok(inside(p), `a GL point at ${p} is outside the view`);
  assert.deepEqual(errors, []);
  await context.close();
});

test('the Gripper window opens a packed grasp scene and draws the fingers and the cap', async () => {
  const { context, page, errors } = await open();
  let s = await state(page);
  assert.deepEqual(s.gripper.presets.map((p) => p.split('/').pop()).sort(),
    ['cap30_sphere.json', 'cap45_flat.json', 'cap45_sphere.json', 'cap50_contour.json', 'cap60_sphere.json']);
  const before = decodePng(await page.screenshot());
  const why = await page.evaluate(() => { try { window.phstudio.script([{ action: 'grasp', request: 'open', file: '/assets/grasps/cap45_sphere.json' },
    { action: 'grasp', request: 'seek', time: 100 }]); return ''; } catch (e) { return e.message; } });
  assert.equal(why, '');
  await frames(page, 3);
  s = await state(page);
  assert.ok(s.gripper.loaded && s.gripper.open);
  assert.ok(Math.abs(s.gripper.time - s.gripper.computed_until) < 1e-9 && s.gripper.time > 8, `the seek ran the regulation to its end: ${s.gripper.time}`);
  assert.equal(s.gripper.summary.holds, true, JSON.stringify(s.gripper.summary.messages));
  assert.deepEqual(s.gripper.summary.fingers.map((f) => f.name), ['thumb', 'index', 'middle']);
  const after = decodePng(await page.screenshot());
  const count = (png, [r, g, b]) => {
    let n = 0;
    for (let y = 0; y < png.height; y += 2) for (let x = 0; x < png.width; x += 2) {
      const [pr, pg, pb] = png.pixel(x, y);
      if (Math.abs(pr - r) + Math.abs(pg - g) + Math.abs(pb - b) <= 40) n++;
    }
    return n;
  };
  for (const c of [[70, 200, 190], [170, 120, 240], [205, 175, 135]]) // index, middle, the cap
    assert.ok(count(after, c) > count(before, c) + 40, `rgb(${c}) drawn ${count(after, c)} times, before ${count(before, c)}`);
  // a failing grasp action changes nothing
  const bad = await page.evaluate(() => { try { window.phstudio.script([{ action: 'grasp', request: 'open', file: '/assets/grasps/none.json' }]); return ''; } catch (e) { return e.message; } });
  assert.match(bad, /script\[0\] \(grasp\): .*none\.json/);
  assert.equal((await state(page)).gripper.summary.name, 'A 45 mm mushroom');
  assert.deepEqual(errors, []);
  await context.close();
});

// ------------------------------------------------------------------ the camera (issue 20) -------------

// The arm's length on the page (CSS px), from the state's projected curve samples.
const armPx = (s) => s.screen.curve.reduce((sum, p, i, a) => (i && p && a[i - 1] ? sum + dist(p, a[i - 1]) : sum), 0);
const inView = (s, p) => {
  const [vx, vy, vw, vh] = s.screen.viewport;
  return p && p[0] >= vx && p[0] <= vx + vw && p[1] >= vy && p[1] <= vy + vh;
};
// A wheel event as the browser would send it, at a point on the canvas.
async function wheel(page, at, init) {
  await page.evaluate(([at, init]) => {
    document.getElementById('canvas').dispatchEvent(new WheelEvent('wheel', { bubbles: true, cancelable: true, clientX: at[0], clientY: at[1], ...init }));
  }, [at, init]);
  await frames(page, 3);
}

test('the wheel zooms by a bounded factor in pixel, line and page mode and as a pinch, keeping the arm in view', async () => {
  const { context, page, errors } = await open();
  let s = await state(page);
  const mid = s.screen.curve[Math.floor(s.screen.curve.length / 2)];
  await page.mouse.move(mid[0], mid[1]);
  await frames(page, 2);
  // [what, the event, the distance's factor]: a notch is 100 px, 3 lines or a page, and one event is at
  // most one notch (0.88); a pinch (Ctrl + wheel, pixels) scales by e^(deltaY / 100)
  const cases = [
    ['a real pixel-mode notch up', null, 0.88],
    ['pixel mode, one notch down', { deltaY: 100, deltaMode: 0 }, 1 / 0.88],
    ['line mode, one notch up', { deltaY: -3, deltaMode: 1 }, 0.88],
    ['line mode, 30 lines down (one event: one notch)', { deltaY: 30, deltaMode: 1 }, 1 / 0.88],
    ['page mode, a page up', { deltaY: -1, deltaMode: 2 }, 0.88],
    ['a pinch out (Ctrl + wheel)', { deltaY: -5, deltaMode: 0, ctrlKey: true }, Math.exp(-0.05)],
    ['a pinch in (Ctrl + wheel)', { deltaY: 5, deltaMode: 0, ctrlKey: true }, Math.exp(0.05)],
  ];
  for (const [what, init, factor] of cases) {
    const before = s;
    if (init) await wheel(page, mid, init);
    else {
      await page.mouse.wheel(0, -100);
      await frames(page, 3);
    }
    s = await state(page);
    const f = s.camera.distance / before.camera.distance;  // to 1e-7: ImGui's wheel is a float (2^-24 of a notch)
    assert.ok(Math.abs(f - factor) < 1e-7, `${what}: the distance changed by ${f}, not ${factor}`);
    const size = armPx(s) / armPx(before);
    assert.ok(size > Math.min(1, 1 / factor) * 0.97 && size < Math.max(1, 1 / factor) * 1.03, `${what}: the arm's size changed by ${size}`);
    for (const p of s.screen.curve) assert.ok(inView(s, p), `${what}: the arm left the view (${p})`);
  }
  // a page reached by real Ctrl + wheel is not zoomed by the browser
  await page.keyboard.down('Control');
  await page.mouse.wheel(0, -5);
  await page.keyboard.up('Control');
  await frames(page, 3);
  assert.deepEqual(await page.evaluate(() => [window.devicePixelRatio, window.visualViewport.scale]), [1, 1]);
  assert.deepEqual(errors, []);
  await context.close();
});

test('a click or a tap without motion leaves the camera as it was; a drag orbits', async () => {
  const { context, page, errors } = await open('', { hasTouch: true });
  const s0 = await state(page);
  const [vx, vy] = s0.screen.viewport;
  const empty = [vx + 8, vy + 8];  // outside the framing's margin: nothing to pick there
  await page.mouse.move(empty[0] + 150, empty[1] + 3);
  await frames(page, 2);
  await page.mouse.move(empty[0], empty[1]);  // the jump and the press in one frame
  await page.mouse.down();
  await frames(page, 2);
  await page.mouse.up();
  await frames(page, 2);
  const cdp = await context.newCDPSession(page);
  const touch = (type, p) => cdp.send('Input.dispatchTouchEvent', { type, touchPoints: p ? [{ x: p[0], y: p[1] }] : [] });
  await touch('touchStart', [empty[0] + 100, empty[1] + 2]);  // a tap far from the last pointer position
  await frames(page, 2);
  await touch('touchEnd');
  await frames(page, 2);
  const s1 = await state(page);
  assert.deepEqual(s1.camera, s0.camera, 'a click or a tap moved the camera');
  await drag(page, empty, [50, 0]);
  const s2 = await state(page);
  assert.ok(Math.abs(s2.camera.yaw - (s0.camera.yaw - 0.008 * 50)) < 1e-9, `a 50 px drag turned the yaw from ${s0.camera.yaw} to ${s2.camera.yaw}`);
  assert.deepEqual(errors, []);
  await context.close();
});

test('a pinch on a phone zooms with the fingers and keeps the arm in view', async () => {
  const { context, page, errors } = await open('', { viewport: { width: 390, height: 844 }, deviceScaleFactor: 3, isMobile: true, hasTouch: true });
  const s0 = await state(page);
  const cdp = await context.newCDPSession(page);
  const c = s0.screen.curve[Math.floor(s0.screen.curve.length / 2)];
  const fingers = (r) => [{ x: c[0] - r, y: c[1] }, { x: c[0] + r, y: c[1] }];
  await cdp.send('Input.dispatchTouchEvent', { type: 'touchStart', touchPoints: fingers(40) });
  await frames(page, 2);
  for (let r = 42; r <= 50; r += 2) {  // the spread grows by 25 %
    await cdp.send('Input.dispatchTouchEvent', { type: 'touchMove', touchPoints: fingers(r) });
    await frames(page, 1);
  }
  await cdp.send('Input.dispatchTouchEvent', { type: 'touchEnd', touchPoints: [] });
  await frames(page, 3);
  const s1 = await state(page);
  const f = s1.camera.distance / s0.camera.distance;
  assert.ok(Math.abs(f - 40 / 50) < 1e-6, `the distance changed by ${f}, the spread by 1.25`);  // five float notches
  for (const p of s1.screen.curve) assert.ok(inView(s1, p), `the arm left the view (${p})`);
  assert.deepEqual(errors, []);
  await context.close();
});

test('the run is a timeline: scrub, arrow keys, the run log downloads as the plan CSV, 1x plays in real time', async () => {
  const { context, page, errors } = await open();
  await page.evaluate(() => window.phstudio.script([{ action: 'play', steps: 60 }, { action: 'scrub', time: 1.0 }]));
  const s = await state(page);
  assert.equal(s.planner.playhead, 20);
  assert.equal(s.planner.timeline_steps, 60);
  assert.equal(s.planner.shown_t, 1.0);
  await page.focus('#canvas');
  await page.keyboard.press('ArrowRight');
  await frames(page, 2);
  assert.equal((await state(page)).planner.playhead, 21);
  await page.keyboard.press('ArrowLeft');
  await frames(page, 1);
  await page.keyboard.press('ArrowLeft');
  await frames(page, 2);
  assert.equal((await state(page)).planner.playhead, 19);
  await page.evaluate(() => window.phstudio.script([{ action: 'scrub', step: 20 }]));
  assert.deepEqual((await state(page)).control_points, s.control_points, 'step 20 again is not the same arm');
  // the whole run's log, as phstudio plan --format csv writes it: the native header, a row a step, and
  // row 20's control points are the arm shown at step 20 exactly (both the shortest round-trip digits)
  const [download] = await Promise.all([page.waitForEvent('download'), page.evaluate(() => window.phstudio.script([{ action: 'export_logs', file: 'run.csv' }]))]);
  assert.equal(download.suggestedFilename(), 'run.csv');
  const rows = fs.readFileSync(await download.path(), 'utf8').trimEnd().split('\n');
  assert.equal(rows.length, 61);
  const names = rows[0].split(',');
  assert.deepEqual(names.slice(0, 5), ['t_s', 'base_x_m', 'base_y_m', 'base_z_m', 'heading_rad']);
  assert.equal(names[names.length - 1], 'yaw_rate_rad_per_s');
  const row = rows[21].split(',');
  assert.equal(Number(row[0]), 1.0);
  const cp = names.indexOf('cp0_x_m');
  for (let k = 0; k < 8; ++k)
    for (let c = 0; c < 3; ++c) assert.equal(Number(row[cp + 3 * k + c]), s.control_points[k][c], `cp${k}[${c}]`);
  // the trail (View > Trail): its points are the log's base and tip at every step to the one shown, exactly
  await page.evaluate(() => window.phstudio.script([{ action: 'overlay', name: 'trail', on: false }]));
  assert.equal((await state(page)).trail, null, 'no trail without View > Trail');
  await page.evaluate(() => window.phstudio.script([{ action: 'overlay', name: 'trail', on: true }]));
  const trail = (await state(page)).trail;
  assert.equal(trail.steps.length, 21);
  const bx = names.indexOf('base_x_m'), tx = names.indexOf('tip_x_m');
  for (let i = 0; i <= 20; ++i) {
    const r = rows[i + 1].split(',');
    assert.equal(trail.steps[i], i);
    for (let c = 0; c < 3; ++c) {
      assert.equal(trail.base[i][c], Number(r[bx + c]), `trail base ${i}[${c}]`);
      assert.equal(trail.tip[i][c], Number(r[tx + c]), `trail tip ${i}[${c}]`);
    }
  }
  // 1x: the playback's accounting is exact whatever the machine's speed (frames over 33 ms or 0.25 s
  // drop their debt): the simulated time the frames' wall time owed (1x: the wall time) is what it
  // simulated + what it dropped + the remainder carried (under one dt). The achieved factor is only printed.
  await page.evaluate(() => window.phstudio.script([{ action: 'reset' }, { action: 'speed', value: 1 }, { action: 'play' }]));
  await page.waitForFunction(() => { const q = JSON.parse(window.phstudio.state()).planner; return !q.playing || q.playback.wall_s >= 5; }, null, { timeout: 60000 });
  await page.evaluate(() => window.phstudio.script([{ action: 'pause' }]));
  await frames(page, 1);
  const after = await state(page);
  const p = after.planner.playback, dt = after.scene.planner.dt;
  assert.ok(p.wall_s > 0 && p.sim_s > 0 && p.dropped_s >= 0 && p.carry_s >= 0 && p.carry_s < dt, JSON.stringify(p));
  assert.ok(Math.abs(p.sim_s + p.dropped_s + p.carry_s - p.owed_s) <= 1e-9 * p.owed_s, `owed ${p.owed_s} s != ${p.sim_s} + ${p.dropped_s} + ${p.carry_s}`);
  assert.ok(Math.abs(p.sim_s + p.dropped_s - p.wall_s) <= dt, `1x: ${p.sim_s} s simulated + ${p.dropped_s} s dropped over ${p.wall_s} s`);
  console.log(`1x in Chromium: ${p.sim_s.toFixed(3)} s simulated, ${p.dropped_s.toFixed(3)} s dropped over ${p.wall_s.toFixed(3)} s of frames, factor ${(p.sim_s / p.wall_s).toFixed(4)}`);
  assert.deepEqual(errors, []);
  await context.close();
});

// File > Copy camera / Paste camera (issue 21) with real keys (Ctrl+Shift+C, Ctrl+Shift+V): the copy is
// the state's camera exactly, on the studio's clipboard and the system's; a paste into the page (the
// browser's paste event, the one time a page may read the system clipboard) becomes the studio's
// clipboard, so a bad JSON pasted is named in the status bar and changes nothing, a good one gives the
// camera back exactly.
test('Copy camera and Paste camera through the clipboard with real keys; a bad paste changes nothing', async () => {
  const { context, page, errors } = await open('', { permissions: ['clipboard-read', 'clipboard-write'] });
  const s0 = await state(page);
  const view = s0.screen.viewport.map(Math.round);
  const imageA = await screenshotPng(page);  // camera A's picture
  await page.focus('#canvas');
  await page.keyboard.press('Control+Shift+C');
  await frames(page, 2);
  const copied = await page.evaluate(() => window.phstudio.clipboard());
  assert.deepEqual(JSON.parse(copied), s0.camera);
  assert.equal((await state(page)).message, `copied the camera: ${copied}`);
  assert.equal(await page.evaluate(() => navigator.clipboard.readText()), copied, 'the system clipboard has the copy too');
  await page.keyboard.press('1');  // the front view: another camera
  await frames(page, 2);
  const front = (await state(page)).camera;
  assert.notDeepEqual(front, s0.camera);
  const imageFront = await screenshotPng(page);
  // a bad camera on the system clipboard, pasted with a real Ctrl+Shift+V
  const bad = JSON.stringify({ ...s0.camera, pitch: 2 });
  await page.evaluate((t) => navigator.clipboard.writeText(t), bad);
  await page.keyboard.press('Control+Shift+V');
  await frames(page, 2);
  assert.equal(await page.evaluate(() => window.phstudio.clipboard()), bad, 'the paste event did not reach the studio');
  const s1 = await state(page);
  assert.deepEqual(s1.camera, front, 'a bad paste changed the camera');
  assert.match(s1.message, /^Paste camera: camera\.pitch: must be within the camera's \[.*\] rad .*, got 2 \(the camera is unchanged\)$/);
  assert.equal(s1.log[s1.log.length - 1].severity, 'error');
  // not JSON at all
  await page.evaluate(() => navigator.clipboard.writeText('a photo, not a camera'));
  await page.keyboard.press('Control+Shift+V');
  await frames(page, 2);
  const s2 = await state(page);
  assert.deepEqual(s2.camera, front);
  assert.match(s2.message, /^Paste camera: invalid JSON in the pasted camera/);
  // the copied text back on the system clipboard, pasted: the first camera exactly
  await page.evaluate((t) => navigator.clipboard.writeText(t), copied);
  await page.keyboard.press('Control+Shift+V');
  await frames(page, 2);
  const s3 = await state(page);
  assert.deepEqual(s3.camera, s0.camera);
  assert.equal(s3.message, 'pasted the camera');
  // the pasted camera draws camera A's picture again: its 3D view pixel for pixel; the front view's
  // (the control: a camera that is not A's) differs from it in many pixels
  const imageBack = await screenshotPng(page);
  const [back, changed] = [differing(imageA, imageBack, view), differing(imageA, imageFront, view)];
  console.log(`Paste camera in Chromium: ${back} of ${view[2] * view[3]} pixels of the 3D view differ from camera A's picture; the front view's differ in ${changed}`);
  assert.equal(back, 0, `the pasted camera's picture is not camera A's (${back} pixels differ)`);
  assert.ok(changed > (view[2] * view[3]) / 100, `the front view's picture is camera A's (${changed} pixels differ): the comparison could not fail`);
  assert.deepEqual(errors, []);
  await context.close();
});

// File > Export video (WebM) (issue 21): the canvas recorded by the browser's own MediaRecorder
// (canvas.captureStream) while the run plays, handed over as a download: a Blob of type video/webm, the
// file ffprobe reads as VP8/VP9 at the canvas's size with its frames, the first and the last different
// (the arm moved while it was recorded).
test('File > Export video (WebM): MediaRecorder records the canvas while the run plays and downloads it', async () => {
  const { context, page, errors } = await open();
  await page.evaluate(() => window.phstudio.script([{ action: 'speed', value: 1 }, { action: 'play' }]));
  await page.evaluate(() => window.phstudio.recordVideo({ fps: 30 }));
  assert.equal(await page.evaluate(() => window.phstudio.recordingVideo()), true);
  const t0 = (await state(page)).planner.t;
  await frames(page, 90);
  const during = await state(page);
  assert.ok(during.planner.playing && during.planner.t > t0, `the run did not play while recording (t ${t0} -> ${during.planner.t})`);
  const [download, blob] = await Promise.all([
    page.waitForEvent('download'),
    page.evaluate(async () => { const b = await window.phstudio.stopVideo(); return { size: b.size, type: b.type }; }),
  ]);
  assert.equal(await page.evaluate(() => window.phstudio.recordingVideo()), false);
  assert.equal(blob.type, 'video/webm');
  assert.ok(blob.size > 1000, `the recording is ${blob.size} bytes`);
  assert.equal(download.suggestedFilename(), 'phstudio.webm');
  const file = await download.path();
  if (process.env.PHSTUDIO_KEEP_WEBM) fs.copyFileSync(file, process.env.PHSTUDIO_KEEP_WEBM);
  assert.equal(fs.statSync(file).size, blob.size);
  assert.match((await state(page)).message, /^recorded [0-9.]+ s of video \([0-9]+ bytes\): phstudio\.webm$/);
  await assert.rejects(page.evaluate(() => window.phstudio.stopVideo()), /not recording a video/);
  // ffmpeg and ffprobe are in the Makefile's PACKAGES (make deps): without them the file cannot be decoded,
  // and the test fails rather than pass on the size alone
  for (const tool of ['ffprobe', 'ffmpeg'])
    assert.equal(spawnSync(tool, ['-version']).status, 0, `${tool} is not installed (make deps installs ffmpeg, in the Makefile's PACKAGES): the WebM file cannot be decoded`);
  {
    const probe = spawnSync('ffprobe', ['-v', 'error', '-count_frames', '-select_streams', 'v:0', '-show_entries',
      'stream=codec_name,width,height,nb_read_frames', '-of', 'json', file], { encoding: 'utf8' });
    assert.equal(probe.status, 0, probe.stderr);
    const st = JSON.parse(probe.stdout).streams[0];
    assert.ok(['vp8', 'vp9'].includes(st.codec_name), st.codec_name);
    assert.deepEqual([st.width, st.height], during.canvas);
    const n = Number(st.nb_read_frames);
    assert.ok(n >= 2, `${n} frames`);
    // every frame decoded at 160 x 100, as recorded (passthrough: the recorder's timestamps are not a constant
    // rate): the first and the last differ (the run played)
    const raw = spawnSync('ffmpeg', ['-v', 'error', '-i', file, '-fps_mode', 'passthrough', '-vf', 'scale=160:100', '-f', 'rawvideo', '-pix_fmt', 'rgb24', '-'], { maxBuffer: 1 << 28 });
    assert.equal(raw.status, 0, `ffmpeg: ${raw.error ?? ''} ${raw.stderr}`);
    const size = 160 * 100 * 3, frameCount = raw.stdout.length / size;
    assert.equal(frameCount, n);
    const first = raw.stdout.subarray(0, size), last = raw.stdout.subarray((frameCount - 1) * size);
    let changed = 0;
    for (let i = 0; i < size; i += 3) changed += Math.abs(first[i] - last[i]) + Math.abs(first[i + 1] - last[i + 1]) + Math.abs(first[i + 2] - last[i + 2]) > 30;
    console.log(`WebM: ${st.codec_name} ${st.width}x${st.height}, ${n} frames, ${blob.size} bytes; ${changed} of 16000 pixels changed from the first frame to the last`);
    assert.ok(changed > 20, `the first and the last frame are the same picture (${changed} pixels differ)`);
  }
  assert.deepEqual(errors, []);
  await context.close();
});

// The same from the File menu with real clicks: Export video (WebM): record starts the recording and
// the run, the same item (now Stop recording) downloads phstudio.webm; Copy camera puts the camera on
// the clipboard. The menu's rows (ImGui's default style, 13 px font) are 17 px apart from y = 33.5.
test('File menu clicks: Export video (WebM) records and downloads, Copy camera copies', async () => {
  const { context, page, errors } = await open();
  const row = (i) => 33.5 + 17 * i;  // 0 Export run log, 1 Export video (WebM), ..., 5 Copy camera, 6 Paste camera
  const click = async (x, y) => {
    await page.mouse.move(x, y);
    await frames(page, 2);
    await page.mouse.down();
    await frames(page, 2);
    await page.mouse.up();
    await frames(page, 3);
  };
  const menuItem = async (i) => {
    await click(18, 9);  // File
    await click(60, row(i));
  };
  await menuItem(1);
  assert.equal(await page.evaluate(() => window.phstudio.recordingVideo()), true, 'the menu did not start the recording');
  const s0 = await state(page);
  assert.equal(s0.planner.playing, true, 'the run does not play while it records');
  assert.match(s0.message, /^recording the canvas as WebM \(video\/webm/);
  await frames(page, 30);
  const [download] = await Promise.all([page.waitForEvent('download'), menuItem(1)]);
  assert.equal(download.suggestedFilename(), 'phstudio.webm');
  assert.ok(fs.statSync(await download.path()).size > 1000);
  assert.equal(await page.evaluate(() => window.phstudio.recordingVideo()), false);
  await page.evaluate(() => window.phstudio.script([{ action: 'pause' }]));
  await frames(page, 2);
  const before = await state(page);
  await menuItem(5);
  assert.deepEqual(JSON.parse(await page.evaluate(() => window.phstudio.clipboard())), before.camera);
  assert.match((await state(page)).message, /^copied the camera: /);
  assert.deepEqual(errors, []);
  await context.close();
});

// A click with real mouse events, a few frames between them; File menu row i (ImGui's default style,
// 13 px font: rows 17 px apart from y = 33.5): 0 Export run log, 1 Export video (WebM), ..., 5 Copy camera.
async function click(page, x, y) {
  await page.mouse.move(x, y);
  await frames(page, 2);
  await page.mouse.down();
  await frames(page, 2);
  await page.mouse.up();
  await frames(page, 3);
}
async function fileMenuItem(page, i) {
  await click(page, 18, 9);  // File
  await click(page, 60, 33.5 + 17 * i);
}

// Export video (WebM) where it cannot record (issue 21): a browser without MediaRecorder (deleted before
// the page's scripts run): File > Export video (WebM): record leaves the run paused where it was and the
// status bar says why. (The other side, a browser that records: the File menu test above, the run plays.)
test('Export video (WebM) in a browser without MediaRecorder: the run does not start, the status bar says why', async () => {
  const { context, page, errors } = await open('', {}, () => { delete window.MediaRecorder; });
  assert.equal(await page.evaluate(() => typeof MediaRecorder), 'undefined');
  const t0 = (await state(page)).planner.t;
  await fileMenuItem(page, 1);
  await frames(page, 10);
  const s = await state(page);
  assert.equal(await page.evaluate(() => window.phstudio.recordingVideo()), false);
  assert.equal(s.planner.playing, false, 'the run started though the recording did not');
  assert.equal(s.planner.t, t0);
  assert.equal(s.message, 'this browser cannot record the canvas (no MediaRecorder)');
  await assert.rejects(page.evaluate(() => window.phstudio.recordVideo()), /this browser cannot record the canvas \(no MediaRecorder\)/);
  assert.deepEqual(errors, []);
  await context.close();
});

// A recording the browser stops itself (issue 21): stopped from outside the studio, an error event, the
// canvas's track ended. Each time the recording is over: what was recorded downloads as phstudio.webm,
// the status bar says why, and the next recording starts (it used to throw "already recording a video").
// The page's recorders are caught as they start (MediaRecorder.prototype.start wrapped before the page runs).
test('a WebM recording the browser stops (from outside, an error, the track ended) is over, and the next one starts', async () => {
  const { context, page, errors } = await open('', {}, () => {
    const start = MediaRecorder.prototype.start;
    window.recorders = [];
    MediaRecorder.prototype.start = function (...a) { window.recorders.push(this); return start.apply(this, a); };
  });
  const stops = [
    ['stopped outside the studio', () => window.recorders.at(-1).stop()],
    ['an error: the encoder failed', () => window.recorders.at(-1).dispatchEvent(new Event('error'))],
    ['the canvas stream ended', () => window.recorders.at(-1).stream.getVideoTracks()[0].dispatchEvent(new Event('ended'))],
  ];
  for (const [k, [why, stop]] of stops.entries()) {
    await page.evaluate(() => window.phstudio.recordVideo({ fps: 30 }));  // throws if the last one is not over
    assert.equal(await page.evaluate(() => window.phstudio.recordingVideo()), true);
    assert.equal(await page.evaluate(() => window.recorders.length), k + 1);
    await frames(page, 20);
    const [download] = await Promise.all([page.waitForEvent('download'), page.evaluate(stop)]);
    assert.equal(download.suggestedFilename(), 'phstudio.webm');
    assert.ok(fs.statSync(await download.path()).size > 0, `${why}: an empty download`);
    assert.equal(await page.evaluate(() => window.phstudio.recordingVideo()), false);
    await frames(page, 1);
    const message = (await state(page)).message;
    assert.ok(message.startsWith(`the browser stopped the recording (${why}): recorded `) && message.endsWith(' bytes): phstudio.webm'), message);
    await assert.rejects(page.evaluate(() => window.phstudio.stopVideo()), /not recording a video/);
  }
  // and a recording the studio stops, as before
  await page.evaluate(() => window.phstudio.recordVideo({ fps: 30 }));
  await frames(page, 20);
  const [download] = await Promise.all([page.waitForEvent('download'), page.evaluate(async () => (await window.phstudio.stopVideo()).size)]);
  assert.ok(fs.statSync(await download.path()).size > 0);
  assert.match((await state(page)).message, /^recorded [0-9.]+ s of video \([0-9]+ bytes\): phstudio\.webm$/);
  assert.deepEqual(errors, []);
  await context.close();
});

// Screenshots in the browser (issue 21): F12 (a real key) downloads phstudio.png, the frame drawn again
// at the canvas's pixels, opaque, its 3D view the canvas's pixel for pixel; phstudio.screenshot({scale: 2}) (View >
// Screenshot's 2x) twice the pixels, the target green at twice its position; 4x four times; a scale of 3
// is refused.
test('F12 downloads a PNG of the frame; at 2x and 4x it has 2 and 4 times the pixels', async () => {
  const { context, page, errors } = await open();
  const s = await state(page);
  await page.focus('#canvas');
  const shot = async (f) => {
    const [download] = await Promise.all([page.waitForEvent('download'), f()]);
    assert.equal(download.suggestedFilename(), 'phstudio.png');
    return decodePng(fs.readFileSync(await download.path()));
  };
  const one = await shot(() => page.keyboard.press('F12'));
  assert.deepEqual([one.width, one.height], s.canvas);
  const canvas = decodePng(await page.screenshot());
  const [vx, vy, vw, vh] = s.screen.viewport.map(Math.round);
  let same = 0, opaque = true;
  for (let y = vy; y < vy + vh; ++y)
    for (let x = vx; x < vx + vw; ++x) {
      const a = one.pixel(x, y), b = canvas.pixel(x, y);
      same += a[0] === b[0] && a[1] === b[1] && a[2] === b[2];
      opaque = opaque && a[3] === 255;
    }
  console.log(`F12 in Chromium: ${same} of ${vw * vh} pixels of the 3D view as the canvas shows them`);
  assert.ok(opaque);
  assert.equal(same, vw * vh, `the screenshot's 3D view is not the canvas's (${same} of ${vw * vh} pixels equal)`);
  assert.match((await state(page)).message, /^downloaded phstudio\.png \(1280 x 800, 1x\)$/);
  for (const k of [2, 4]) {
    const big = await shot(() => page.evaluate((k) => window.phstudio.screenshot({ scale: k }), k));
    assert.deepEqual([big.width, big.height], [k * s.canvas[0], k * s.canvas[1]]);
    const [r, g, b, a] = big.pixel(Math.round(k * s.screen.target[0]), Math.round(k * s.screen.target[1]));
    assert.ok(g > r + 40 && g > b + 40 && a === 255, `the target's pixel at ${k}x is rgba(${r}, ${g}, ${b}, ${a}), not green`);
  }
  await assert.rejects(page.evaluate(() => window.phstudio.screenshot({ scale: 3 })), /the scale must be 1, 2 or 4, got 3/);
  assert.deepEqual(errors, []);
  await context.close();
});
