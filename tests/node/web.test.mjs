// The web page in a real browser (Debian's Chromium, driven by playwright-core; no browser
// download) against `holonav --sim --fast` (the simulated Pepper at 10x the wall clock): pair,
// calibrate and watch the progress reach done, align from a dragged guess, tap a goal and see
// the robot arrive, press Stop while it moves and see it stop, and read an error on the page.
// Screenshots of each page go to $HOLONAV_ARTIFACTS (default: ./artifacts).
//   node --test web.test.mjs      (HOLONAV_BIN: the holonav executable; CHROMIUM: the browser)
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { createReadStream, mkdirSync, readFileSync, statSync } from 'node:fs';
import { createServer } from 'node:http';
import { extname, join, normalize } from 'node:path';
import { chromium } from 'playwright-core';
import { startHolonav } from './holonav.mjs';

const artifacts = process.env.HOLONAV_ARTIFACTS ?? 'artifacts';
// The simulated robot starts here (SimServiceOptions' default: willow's long corridor).
const START = { x: 40.0, y: 45.0, yaw: -2.0 };
let server, browser, page, url, base, stateDir, files, filesOrigin;

/// A static server for tests/node (the roslib viewer and node_modules), as a user's own web
/// server would serve a roslibjs page.
function serveFiles() {
  const types = { '.html': 'text/html', '.js': 'text/javascript', '.mjs': 'text/javascript', '.json': 'application/json' };
  const root = process.cwd();
  files = createServer((req, res) => {
    const path = normalize(decodeURIComponent(new URL(req.url, 'http://x').pathname));
    const full = join(root, path);
    if (!full.startsWith(root) || !statSync(full, { throwIfNoEntry: false })?.isFile()) {
      res.writeHead(404).end();
      return;
    }
    res.writeHead(200, { 'Content-Type': types[extname(full)] ?? 'application/octet-stream' });
    createReadStream(full).pipe(res);
  });
  return new Promise((resolve) => files.listen(0, '127.0.0.1', () => resolve(files.address().port)));
}

before(async () => {
  mkdirSync(artifacts, { recursive: true });
  filesOrigin = `http://127.0.0.1:${await serveFiles()}`;
  // The login URL, as the tablet opens it: the operator key in the fragment.
  const started = await startHolonav(['--fast', '--allow-origin', filesOrigin],
    /open (http:\/\/127\.0\.0\.1:\d+\/)(#key=[0-9a-f]{32})/);
  ({ proc: server, dir: stateDir } = started);
  [url, base] = [started.match[1] + started.match[2], started.match[1]];
  browser = await chromium.launch({
    executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium',
    headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  page = await browser.newPage({ viewport: { width: 1280, height: 800 } });  // Pepper's tablet
  await page.goto(url);
});

after(async () => {
  await browser?.close();
  server?.kill();
  files?.close();
});

const state = () => page.evaluate(() => window.holonav.state());
async function until(predicate, ms, what) {
  const deadline = Date.now() + ms;
  for (;;) {
    const s = await state();
    if (s && predicate(s)) return s;
    if (Date.now() > deadline) {
      const shown = await page.textContent('#error');
      throw new Error(`timed out waiting for ${what}: ${s?.state} (${s?.reason}); the page says: ${shown}`);
    }
    await page.waitForTimeout(100);
  }
}
async function drag(canvas, from, to) {
  const a = await page.evaluate(([c, x, y]) => window.holonav.toClient(c, x, y), [canvas, ...from]);
  const b = await page.evaluate(([c, x, y]) => window.holonav.toClient(c, x, y), [canvas, ...to]);
  await page.mouse.move(a[0], a[1]);
  await page.mouse.down();
  for (let i = 1; i <= 10; ++i) await page.mouse.move(a[0] + ((b[0] - a[0]) * i) / 10, a[1] + ((b[1] - a[1]) * i) / 10);
  await page.mouse.up();
}
const shot = (name) => page.screenshot({ path: join(artifacts, `${name}.png`) });

test('the tablet logs in from its URL, and the key leaves the address bar', async () => {
  await until((s) => s.state !== undefined, 10000, 'the first state');
  assert.ok(!page.url().includes('key='), `the address still holds the key: ${page.url()}`);
  assert.equal(await page.isVisible('#login'), false);
  const cookies = await page.context().cookies();
  const session = cookies.find((c) => c.name === 'holonav_session');
  assert.ok(session, 'a session cookie');
  assert.equal(session.httpOnly, true);
  assert.equal(session.sameSite, 'Strict');
  assert.equal(await page.evaluate(() => document.cookie), '', 'the page cannot read it');
});

test('pairing shows a 6-digit code and the QR code, and the device is connected', async () => {
  await until((s) => s.device.connected, 10000, 'the simulated app');
  await page.click('#pair');
  await page.waitForFunction(() => /^\d{6}$/.test(document.getElementById('pair-code').textContent));
  assert.equal(await page.isVisible('#pair-qr'), true);
  // What the page shows, waited on (a state read a moment earlier may be older than the page).
  await page.waitForFunction(
    () => /^connected/.test(document.getElementById('device-connected').textContent) &&
      document.getElementById('device-tracking').textContent === 'PositionalTrackingActive',
    null, { timeout: 10000 });
  await shot('1-pairing');
});

test('calibration: start, the progress bar moves, the result appears', async () => {
  await page.click('#tabs a[data-tab="calibration"]');
  await page.check('input[value="two-rotation"]');
  await page.click('#calibrate');
  await until((s) => s.calibration.state === 'running' && s.calibration.progress > 0.2, 20000, 'progress');
  const bar = await page.$eval('#calibration-bar', (e) => parseFloat(e.style.width));
  assert.ok(bar > 0, `the bar is at ${bar} %`);
  await shot('2-calibration-running');
  const done = await until((s) => s.calibration.state !== 'running', 60000, 'the calibration');
  assert.equal(done.calibration.state, 'done', done.calibration.last_error);
  await page.waitForFunction(() => document.getElementById('calibration-translation').textContent.includes('mm'));
  await shot('3-calibration-done');
});

test('alignment from a dragged guess', async () => {
  await page.click('#tabs a[data-tab="alignment"]');
  await page.waitForFunction(() => window.holonav.state().localization.world_T_foot !== null);
  await page.waitForTimeout(500);  // the render arrives
  // The guess starts at the map's centre, facing +x: drag it to about where the robot is,
  // then turn the handle (1.5 m ahead) to about its heading.
  const map = await page.evaluate(async () => (await fetch('/api/map')).json());
  const centre = [map.width * map.resolution / 2, map.height * map.resolution / 2];
  const rough = [START.x + 0.3, START.y - 0.25];
  await drag('align-map', centre, rough);
  await page.click('#align-zoom-in');  // zoom in on the guess to turn it precisely
  await page.click('#align-zoom-in');
  const handle = await page.evaluate(() => window.holonav.handle());
  await drag('align-map', handle,
    [rough[0] + 1.5 * Math.cos(START.yaw + 0.08), rough[1] + 1.5 * Math.sin(START.yaw + 0.08)]);
  await shot('4-alignment-guess');
  await page.click('#align');
  const aligned = await until((s) => s.alignment.aligned, 10000, 'the alignment');
  assert.ok(aligned.alignment.inlier_ratio > 0.5);
  await page.waitForFunction(() => document.getElementById('alignment-score').textContent.startsWith('aligned'));
  await shot('5-alignment-done');
});

test('navigation: tap a goal, the robot arrives', async () => {
  await page.click('#accept-alignment');
  await until((s) => s.state === 'idle', 10000, 'idle');
  const goal = [33.0, 29.0];
  await drag('nav-map', goal, [goal[0] - 1.0, goal[1] - 1.2]);  // tap, drag for the heading
  await until((s) => s.navigation.state === 'navigating', 5000, 'navigating');
  await page.waitForTimeout(1500);
  await page.check('#nav-follow');  // follow the robot for the picture, then the whole map again
  // What the sensors see, as the page draws it: the laser returns (the corridor's walls).
  const live = await page.evaluate(async () => (await fetch('/api/obstacles')).json());
  assert.equal(live.frame, 'map');
  assert.ok(Array.isArray(live.cells), JSON.stringify(live));
  assert.ok(live.returns.length > 0, 'no laser returns while driving down a corridor');
  await page.waitForTimeout(600);  // a poll has drawn them
  await shot('6-navigation-moving');
  await page.uncheck('#nav-follow');
  const done = await until((s) => s.navigation.state === 'idle', 120000, 'the goal');
  assert.equal(done.navigation.last_result, 'goal reached');
  const p = done.localization.map_T_foot;
  assert.ok(Math.hypot(p[0] - goal[0], p[1] - goal[1]) < 0.15, `ended at ${p}`);
  await shot('7-navigation-arrived');
});

test('Stop while moving stops the robot', async () => {
  await drag('nav-map', [40.0, 45.0], [40.0, 46.0]);
  await until((s) => s.navigation.state === 'navigating', 5000, 'navigating');
  await page.waitForTimeout(1000);
  await page.click('#stop');
  const stopped = await until((s) => s.navigation.state === 'idle', 2000, 'the stop');
  assert.equal(stopped.navigation.last_result, 'stopped');
  await page.waitForTimeout(1000);  // 10 s of robot time: the base has decelerated
  const a = (await state()).localization.map_T_foot;
  await page.waitForTimeout(500);
  const b = (await state()).localization.map_T_foot;
  assert.ok(Math.hypot(a[0] - b[0], a[1] - b[1]) < 0.03, `still moving: ${a} -> ${b}`);
  await shot('8-stopped');
});

test('an error from the service is readable on the page', async () => {
  await drag('nav-map', [3.0, 50.0], [3.0, 50.0]);  // a goal in unknown space (an obstacle)
  await page.waitForSelector('#error:not([hidden])');
  assert.match(await page.textContent('#error'), /outside the floor map|obstacle/);
  await shot('9-error');
});

test('a laptop without the key sees the login form, and Stop still works', async () => {
  const laptop = await browser.newContext({ viewport: { width: 1280, height: 800 } });
  const other = await laptop.newPage();
  await other.goto(base);
  await other.waitForSelector('#login:not([hidden])');
  assert.equal(await other.isVisible('#content'), false);
  const status = await other.evaluate(async () => (await fetch('/api/state')).status);
  assert.equal(status, 401);
  const pair = await other.evaluate(async () => {
    const r = await fetch('/api/pair', { method: 'POST', headers: { 'Content-Type': 'application/json' } });
    return { status: r.status, body: await r.text() };
  });
  assert.equal(pair.status, 401);
  assert.ok(!pair.body.includes('token'), pair.body);
  const stop = await other.evaluate(async () => (await fetch('/api/stop', { method: 'POST' })).status);
  assert.equal(stop, 200);
  // A wrong key is refused on the page.
  await other.fill('#login-key', '0123456789abcdef0123456789abcdef');
  await other.click('#login-form button');
  await other.waitForSelector('#login-error:not([hidden])');
  assert.match(await other.textContent('#login-error'), /wrong operator key/);
  await other.screenshot({ path: join(artifacts, '10-login-form.png') });
  await laptop.close();
});

test('a login code held on the tablet logs a laptop in once; the typed key does too', async () => {
  await page.click('#tabs a[data-tab="pairing"]');
  const box = await page.locator('#login-code').boundingBox();
  const linkResponse = page.waitForResponse((r) => r.url().endsWith('/api/login-link'));
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.down();  // held: the QR code shows
  const link = await (await linkResponse).json();
  await page.waitForSelector('#login-qr-box:not([hidden])');
  await shot('11-login-code');
  await page.mouse.up();  // released: it hides
  await page.waitForSelector('#login-qr-box', { state: 'hidden' });
  assert.match(link.url, /#login=[0-9a-f]{32}$/);

  const laptop = await browser.newContext({ viewport: { width: 1280, height: 800 } });
  const other = await laptop.newPage();
  await other.goto(link.url);
  await other.waitForFunction(() => window.holonav.state() !== null);
  assert.ok(!other.url().includes('login='), other.url());
  // The same link again, in another browser: refused.
  const third = await (await browser.newContext()).newPage();
  await third.goto(link.url);
  await third.waitForSelector('#login-error:not([hidden])');
  assert.match(await third.textContent('#login-error'), /wrong, used or expired/);
  // The typed key.
  const key = new URL(url).hash.slice('#key='.length);
  await third.fill('#login-key', key);
  await third.click('#login-form button');
  await third.waitForFunction(() => window.holonav.state() !== null);
  assert.equal(await third.isVisible('#login'), false);
  await laptop.close();
});

test('a roslibjs page (the npm roslib modules) draws /map and the robot from /holonav/foot_pose and /tf', async () => {
  const out = readFileSync(join(stateDir, 'holonav-token'), 'utf8').trim();
  const bridgePort = await page.evaluate(async () => {
    const r = await fetch('/api/pair', { method: 'POST', headers: { 'Content-Type': 'application/json' } });
    return new URL((await r.json()).url).port;
  });
  const bridge = `ws://127.0.0.1:${bridgePort}/?token=${out}`;
  const viewer = await (await browser.newContext({ viewport: { width: 1280, height: 800 } })).newPage();
  const errors = [];
  viewer.on('pageerror', (e) => errors.push(e.message));
  await viewer.goto(`${filesOrigin}/viewer/index.html?bridge=${encodeURIComponent(bridge)}`);
  await viewer.waitForFunction(() => window.viewer?.map && window.viewer.foot.length >= 10 && window.viewer.tf >= 5,
    null, { timeout: 30000 });
  assert.deepEqual(errors, []);
  const seen = await viewer.evaluate(() => window.viewer);
  const mapMeta = await page.evaluate(async () => (await fetch('/api/map')).json());
  assert.equal(seen.map.width, mapMeta.width);
  assert.equal(seen.map.height, mapMeta.height);
  // The robot as drawn: the pixel at its last foot pose is the viewer's red.
  const [x, y] = seen.foot.at(-1);
  const rgb = await viewer.evaluate(([x, y]) => {
    const [px, py] = window.viewerToPixel(x, y);
    return [...document.getElementById('view').getContext('2d').getImageData(Math.round(px), Math.round(py), 1, 1).data];
  }, [x, y]);
  assert.deepEqual(rgb.slice(0, 3), [255, 0, 0], `at the robot: ${rgb}`);
  const truth = (await state()).localization.map_T_foot;
  assert.ok(Math.hypot(truth[0] - x, truth[1] - y) < 0.5, `viewer ${x},${y} vs page ${truth}`);
  await viewer.screenshot({ path: join(artifacts, '12-roslib-viewer.png') });
});
