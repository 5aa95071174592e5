// HoloNav's page. One live state (from the /api/events websocket, GET /api/state's JSON, see
// docs/api.md) drives every view; user actions are POSTs whose errors are shown on the page.
// Map frame: metres, x right, y up on the screen; yaw counter-clockwise from +x.
'use strict';

const $ = (id) => document.getElementById(id);
let state = null;          // the latest /api/state
let map = null;            // /api/map metadata, plus .image (an Image)
let render = [];           // the HoloLens walls, world frame [[x, y], ...]
let guess = null;          // the alignment guess: the robot on the map {x, y, yaw}

// ------------------------------------------------------------------------------ API

function showError(message) {
  const box = $('error');
  box.textContent = message;
  box.hidden = !message;
}

async function api(method, path, body) {
  const options = { method, headers: { 'Content-Type': 'application/json' } };
  if (body !== undefined) options.body = JSON.stringify(body);
  try {
    const response = await fetch(path, options);
    const text = await response.text();
    const json = text ? JSON.parse(text) : {};
    if (response.status === 401 && path !== '/api/login') showLogin('');
    if (!response.ok) throw new Error(json.error || `${response.status} ${response.statusText}`);
    showError('');
    return json;
  } catch (error) {
    showError(error.message);
    return null;
  }
}

function connectEvents() {
  const scheme = location.protocol === 'https:' ? 'wss' : 'ws';
  const ws = new WebSocket(`${scheme}://${location.host}/api/events`);
  ws.onmessage = (event) => {
    state = JSON.parse(event.data);
    update();
  };
  ws.onclose = async () => {
    $('state').textContent = 'reconnecting…';
    $('state').dataset.state = 'lost';
    // The upgrade is refused without a session (a restarted robot forgot it): log in again.
    const r = await fetch('/api/state').catch(() => null);
    if (r && r.status === 401) return showLogin('');
    setTimeout(connectEvents, 1000);
  };
}

// ---------------------------------------------------------------------------- login
// The page logs in once with the operator key (docs/api.md, "Security model"): from the
// address's fragment (#key=... as Pepper's tablet opens it, #login=... from a login code shown
// on the tablet), or typed into the login form. The server answers with an HttpOnly session
// cookie; the page removes the key from the address bar at once and never stores it.

/// {key} or {link} from the fragment, which is then removed from the address (and history).
function takeCredentialFromHash() {
  const params = new URLSearchParams(location.hash.slice(1));
  const key = params.get('key'), link = params.get('login');
  if (!key && !link) return null;
  history.replaceState(null, '', `${location.pathname}${location.search}#pairing`);
  return key ? { key } : { link };
}

async function login(credential) {
  const r = await api('POST', '/api/login', credential);
  if (!r) {
    showLogin($('error').textContent);
    return false;
  }
  $('login').hidden = true;
  $('content').hidden = false;
  return true;
}

function showLogin(message) {
  $('login').hidden = false;
  $('content').hidden = true;
  $('login-error').textContent = message;
  $('login-error').hidden = !message;
  $('state').textContent = 'log in';
  $('state').dataset.state = 'lost';
}

/// While "Show login code" is held, a one-time login link (5 minutes) as a QR code.
function holdForLoginCode() {
  const button = $('login-code');
  let shown = false;
  const show = async (e) => {
    e.preventDefault();
    // Captured: the page may move under the finger (an error line disappears) without a leave.
    button.setPointerCapture(e.pointerId);
    shown = true;
    const r = await api('POST', '/api/login-link');
    if (!r || !shown) return;
    $('login-qr').src = r.qr;
    $('login-url').textContent = `valid ${Math.round(r.expires_in_s / 60)} minutes, once`;
    $('login-qr-box').hidden = false;
  };
  const hide = () => {
    shown = false;
    $('login-qr-box').hidden = true;
    $('login-qr').removeAttribute('src');
  };
  button.addEventListener('pointerdown', show);
  for (const type of ['pointerup', 'pointerleave', 'pointercancel']) button.addEventListener(type, hide);
}

// ----------------------------------------------------------------------- map views

/// Draws the floor map in a canvas, fitted; converts between canvas pixels and the map.
/// Zoom (1 = the whole map) is about `focus()`, a map point (the robot), when zoomed in.
class MapView {
  constructor(canvas, focus) {
    this.canvas = canvas;
    this.ctx = canvas.getContext('2d');
    this.zoom = 1;
    this.focus = focus;
    canvas.addEventListener('wheel', (e) => {
      e.preventDefault();
      this.setZoom(this.zoom * (e.deltaY < 0 ? 1.25 : 0.8));
    }, { passive: false });
  }
  setZoom(zoom) {
    this.zoom = Math.min(12, Math.max(1, zoom));
    update();
  }
  fit() {
    const rect = this.canvas.getBoundingClientRect();
    const ratio = window.devicePixelRatio || 1;
    this.canvas.width = Math.max(1, Math.round(rect.width * ratio));
    this.canvas.height = Math.max(1, Math.round(rect.height * ratio));
    this.ratio = ratio;
    // Fitted to the map's known part (a scanned map is mostly unknown grey round the building).
    const b = map.bounds || { c0: 0, r0: 0, c1: map.width, r1: map.height };
    const bw = b.c1 - b.c0, bh = b.r1 - b.r0;
    const s = this.zoom * Math.min(this.canvas.width / bw, this.canvas.height / bh);
    this.scale = s;  // device pixels per cell
    this.ox = (this.canvas.width - s * bw) / 2 - s * b.c0;
    this.oy = (this.canvas.height - s * bh) / 2 - s * b.r0;
    const f = this.zoom > 1 && this.focus();
    if (f) {  // put the focus at the centre
      const cx = (f[0] - map.origin[0]) / map.resolution, cy = (f[1] - map.origin[1]) / map.resolution;
      this.ox = this.canvas.width / 2 - cx * s;
      this.oy = this.canvas.height / 2 - (map.height - cy) * s;
    }
  }
  toPixel(x, y) {  // map metres -> device pixels
    const cx = (x - map.origin[0]) / map.resolution, cy = (y - map.origin[1]) / map.resolution;
    return [this.ox + cx * this.scale, this.oy + (map.height - cy) * this.scale];
  }
  toMap(clientX, clientY) {  // a pointer event's client position -> map metres
    const rect = this.canvas.getBoundingClientRect();
    const px = (clientX - rect.left) * this.ratio, py = (clientY - rect.top) * this.ratio;
    const cx = (px - this.ox) / this.scale, cy = map.height - (py - this.oy) / this.scale;
    return [map.origin[0] + cx * map.resolution, map.origin[1] + cy * map.resolution];
  }
  toClient(x, y) {  // map metres -> client position (tests, pointer hit tests)
    const rect = this.canvas.getBoundingClientRect();
    const [px, py] = this.toPixel(x, y);
    return [rect.left + px / this.ratio, rect.top + py / this.ratio];
  }
  metres(m) { return (m / map.resolution) * this.scale; }
  clear() {
    this.fit();
    const c = this.ctx;
    c.fillStyle = '#cdd3de';
    c.fillRect(0, 0, this.canvas.width, this.canvas.height);
    c.imageSmoothingEnabled = false;
    c.drawImage(map.image, this.ox, this.oy, this.scale * map.width, this.scale * map.height);
  }
  /// A robot at pose [x, y, yaw]: its footprint (a circle of Pepper's radius, to scale, at
  /// least 7 px) and a wedge pointing where it faces.
  robot(pose, color, radius = 0.25) {
    if (!pose) return;
    const c = this.ctx, [px, py] = this.toPixel(pose[0], pose[1]);
    const r = Math.max(7 * this.ratio, this.metres(radius));
    c.fillStyle = color;
    c.strokeStyle = '#fff';
    c.lineWidth = 2 * this.ratio;
    c.beginPath();
    c.arc(px, py, r, 0, 2 * Math.PI);
    c.fill();
    c.stroke();
    const a = pose[2], tip = 1.9 * r;
    c.beginPath();
    c.moveTo(px + tip * Math.cos(a), py - tip * Math.sin(a));
    c.lineTo(px + 0.7 * r * Math.cos(a + 2.3), py - 0.7 * r * Math.sin(a + 2.3));
    c.lineTo(px + 0.7 * r * Math.cos(a - 2.3), py - 0.7 * r * Math.sin(a - 2.3));
    c.closePath();
    c.fillStyle = '#fff';
    c.fill();
    c.strokeStyle = color;
    c.stroke();
  }
  /// Square cells of `size` metres centred on the points, and dots at other points.
  cells(points, size, color) {
    const c = this.ctx, w = Math.max(2, this.metres(size));
    c.fillStyle = color;
    for (const [x, y] of points || []) {
      const [px, py] = this.toPixel(x, y);
      c.fillRect(px - w / 2, py - w / 2, w, w);
    }
  }
  dots(points, color) {
    const c = this.ctx, r = Math.max(2, 2 * this.ratio);
    c.fillStyle = color;
    for (const [x, y] of points || []) {
      const [px, py] = this.toPixel(x, y);
      c.beginPath();
      c.arc(px, py, r, 0, 2 * Math.PI);
      c.fill();
    }
  }
  path(points, color) {
    if (!points || points.length < 2) return;
    const c = this.ctx;
    c.strokeStyle = color;
    c.lineWidth = 3 * this.ratio;
    c.beginPath();
    points.forEach(([x, y], i) => {
      const [px, py] = this.toPixel(x, y);
      if (i === 0) c.moveTo(px, py); else c.lineTo(px, py);
    });
    c.stroke();
  }
}

const alignView = new MapView($('align-map'), () => guess && [guess.x, guess.y]);
const navView = new MapView($('nav-map'), () => state && state.localization.map_T_foot);
let obstacles = null;  // /api/obstacles: the live layer's cells and the laser returns

/// The bounding box (image rows from the top, columns) of the map's known cells (not 205 grey).
function knownBounds(image) {
  const canvas = document.createElement('canvas');
  canvas.width = image.width;
  canvas.height = image.height;
  const c = canvas.getContext('2d');
  c.drawImage(image, 0, 0);
  const data = c.getImageData(0, 0, image.width, image.height).data;
  let c0 = image.width, r0 = image.height, c1 = -1, r1 = -1;
  for (let r = 0; r < image.height; ++r) {
    for (let col = 0; col < image.width; ++col) {
      if (data[4 * (r * image.width + col)] === 205) continue;
      if (col < c0) c0 = col;
      if (col > c1) c1 = col;
      if (r < r0) r0 = r;
      if (r > r1) r1 = r;
    }
  }
  if (c1 < 0) return null;
  const margin = 10;  // cells
  return { c0: Math.max(0, c0 - margin), r0: Math.max(0, r0 - margin),
           c1: Math.min(image.width, c1 + 1 + margin), r1: Math.min(image.height, r1 + 1 + margin) };
}

/// map_T_world for the guess: the robot at the guess, wherever it is in the HoloLens world.
function guessMapTWorld() {
  const w = state && state.localization.world_T_foot;
  if (!guess || !w) return null;
  const yaw = guess.yaw - w[2];
  const c = Math.cos(yaw), s = Math.sin(yaw);
  return { yaw, c, s, x: guess.x - (c * w[0] - s * w[1]), y: guess.y - (s * w[0] + c * w[1]) };
}

function handlePosition() {  // the rotation handle, 60 px ahead of the guess at any zoom
  const d = (60 * alignView.ratio / alignView.scale) * map.resolution;
  return [guess.x + d * Math.cos(guess.yaw), guess.y + d * Math.sin(guess.yaw)];
}

function drawAlignment() {
  if (!map || !map.image.complete) return;
  alignView.clear();
  if (!guess) return;
  const T = guessMapTWorld(), c = alignView.ctx;
  if (T) {
    c.fillStyle = '#ff7a00';
    const size = Math.max(1.5, alignView.scale * 0.8);
    for (const [wx, wy] of render) {
      const [px, py] = alignView.toPixel(T.x + T.c * wx - T.s * wy, T.y + T.s * wx + T.c * wy);
      c.fillRect(px - size / 2, py - size / 2, size, size);
    }
  }
  alignView.robot([guess.x, guess.y, guess.yaw], '#2d6cdf');
  const [hx, hy] = alignView.toPixel(...handlePosition());
  c.fillStyle = '#ffd400';
  c.strokeStyle = '#1d2330';
  c.beginPath();
  c.arc(hx, hy, 12 * alignView.ratio, 0, 2 * Math.PI);
  c.fill();
  c.stroke();
}

let goalDraft = null;  // {x, y, yaw|null} while the user taps / drags a goal

function drawNavigation() {
  if (!map || !map.image.complete) return;
  navView.clear();
  if (!state) return;
  if ($('nav-follow').checked && navView.zoom < 3) navView.zoom = 3;
  if (obstacles) {
    navView.cells(obstacles.cells, obstacles.cell_m, '#e67e22');
    navView.dots(obstacles.returns, '#c0392b');
  }
  navView.path(state.navigation.path, '#2d6cdf');
  const goal = goalDraft ? [goalDraft.x, goalDraft.y, goalDraft.yaw ?? 0] : state.navigation.goal;
  if (goal) navView.robot(goal, '#2e8b57', 0.15);
  navView.robot(state.localization.map_T_device, '#ff7a00', 0.12);
  navView.robot(state.localization.map_T_foot, state.localization.state === 'ok' ? '#1d2330' : '#c0392b');
}

// ----------------------------------------------------------------------- the views

const fmt = (v, digits = 1) => (v === null || v === undefined ? '–' : Number(v).toFixed(digits));

function update() {
  if (!state) return;
  $('state').textContent = state.state.replaceAll('_', ' ');
  $('state').dataset.state = state.state;
  $('reason').textContent = state.reason;
  $('device-connected').textContent = state.device.connected ? 'connected' : 'not connected';
  $('device-tracking').textContent = state.device.tracking;
  $('device-poses').textContent = state.device.poses;

  const cal = state.calibration;
  $('calibration-state').textContent = cal.state + (cal.last_error ? ` (last attempt: ${cal.last_error})` : '');
  $('calibration-step').textContent = cal.state === 'running' ? cal.step : (cal.result ? 'done' : '–');
  $('calibration-bar').style.width = `${Math.round(100 * (cal.state === 'running' ? cal.progress : (cal.result ? 1 : 0)))}%`;
  $('calibrate').disabled = cal.state === 'running';
  $('cancel-calibration').disabled = cal.state !== 'running';
  if (cal.result) {
    const p = cal.result.head_T_device.position, q = cal.result.head_T_device.orientation;
    $('calibration-translation').textContent =
      `${fmt(1000 * p.x)}, ${fmt(1000 * p.y)}, ${fmt(1000 * p.z)} mm`;
    const angle = 2 * Math.acos(Math.min(1, Math.abs(q.w)));
    $('calibration-rotation').textContent = `${fmt((angle * 180) / Math.PI, 2)}° (${cal.result.method}, ${cal.result.created})`;
    const t = cal.result.stddev_translation_m, r = cal.result.stddev_rotation_rad;
    $('calibration-std').textContent =
      `${t.map((v) => fmt(v === null ? null : 1000 * v, 2)).join(' / ')} mm, ${r.map((v) => fmt(v === null ? null : 1000 * v, 2)).join(' / ')} mrad`;
    drawResiduals(cal.result.residual_rms);
  }

  const al = state.alignment;
  $('alignment-score').textContent = al.aligned
    ? `aligned: ${fmt(100 * al.inlier_ratio, 0)} % of the walls match, ${fmt(100 * al.residual_rms_m, 1)} cm RMS, ${al.reanchors} re-anchorings`
    : 'not aligned';
  if (!guess && map) {
    guess = state.localization.map_T_foot
      ? { x: state.localization.map_T_foot[0], y: state.localization.map_T_foot[1], yaw: state.localization.map_T_foot[2] }
      : { x: map.origin[0] + (map.width * map.resolution) / 2, y: map.origin[1] + (map.height * map.resolution) / 2, yaw: 0 };
  }
  $('localization-state').textContent = state.localization.state;
  $('navigation-state').textContent = state.navigation.state;
  $('navigation-result').textContent = state.navigation.last_result;
  // Why the robot stands still while it has a goal.
  const waiting = state.navigation.state !== 'idle' ? (state.navigation.waiting || '') : '';
  $('navigation-waiting').textContent = waiting;
  $('navigation-waiting').hidden = !waiting;
  drawAlignment();
  drawNavigation();
}

function drawResiduals(residuals) {
  const canvas = $('residuals'), c = canvas.getContext('2d');
  const terms = Object.entries(residuals || {});
  c.clearRect(0, 0, canvas.width, canvas.height);
  if (!terms.length) return;
  const max = Math.max(...terms.map(([, v]) => v || 0), 1e-12);
  const w = canvas.width / terms.length;
  c.font = '13px system-ui';
  terms.forEach(([name, value], i) => {
    const h = ((value || 0) / max) * (canvas.height - 40);
    c.fillStyle = '#2d6cdf';
    c.fillRect(i * w + 10, canvas.height - 20 - h, w - 20, h);
    c.fillStyle = '#1d2330';
    c.fillText(name, i * w + 10, canvas.height - 5);
    c.fillText(Number(value).toPrecision(3), i * w + 10, canvas.height - 25 - h);
  });
}

function showTab() {
  const tab = (location.hash || '#pairing').slice(1);
  for (const section of document.querySelectorAll('section.tab')) section.hidden = section.id !== tab;
  for (const a of document.querySelectorAll('#tabs a')) a.classList.toggle('active', a.dataset.tab === tab);
  if (tab === 'alignment') loadRender();
  update();
}

/// The live obstacles twice a second while the navigation view shows (a plain fetch: a poll
/// must not clear or raise the page's error line).
function pollObstacles() {
  setInterval(async () => {
    if ((location.hash || '#pairing') !== '#navigation' || !map) return;
    try {
      const response = await fetch('/api/obstacles');
      if (!response.ok) return;
      obstacles = await response.json();
      drawNavigation();
    } catch (error) {
      // the next poll tries again
    }
  }, 500);
}

async function loadRender() {
  const r = await api('GET', '/api/render');
  if (r) render = r.points;
  drawAlignment();
}

// ----------------------------------------------------------------------- gestures

function dragOnAlignment() {
  const canvas = alignView.canvas;
  let mode = null, last = null;
  canvas.addEventListener('pointerdown', (e) => {
    if (!guess) return;
    const p = alignView.toMap(e.clientX, e.clientY);
    const [hx, hy] = handlePosition();
    const toHandle = Math.hypot(p[0] - hx, p[1] - hy), toRobot = Math.hypot(p[0] - guess.x, p[1] - guess.y);
    mode = toHandle < toRobot ? 'rotate' : 'move';  // the handle, or the robot and its walls
    last = p;
    canvas.setPointerCapture(e.pointerId);
  });
  canvas.addEventListener('pointermove', (e) => {
    if (!mode) return;
    const p = alignView.toMap(e.clientX, e.clientY);
    if (mode === 'rotate') {
      guess.yaw = Math.atan2(p[1] - guess.y, p[0] - guess.x);
    } else {
      guess.x += p[0] - last[0];
      guess.y += p[1] - last[1];
    }
    last = p;
    drawAlignment();
  });
  canvas.addEventListener('pointerup', () => { mode = null; });
}

function tapOnNavigation() {
  const canvas = navView.canvas;
  let start = null;
  canvas.addEventListener('pointerdown', (e) => {
    const [x, y] = navView.toMap(e.clientX, e.clientY);
    start = [e.clientX, e.clientY];
    goalDraft = { x, y, yaw: null };
    canvas.setPointerCapture(e.pointerId);
    drawNavigation();
  });
  canvas.addEventListener('pointermove', (e) => {
    if (!goalDraft || !start || Math.hypot(e.clientX - start[0], e.clientY - start[1]) < 12) return;
    const p = navView.toMap(e.clientX, e.clientY);
    goalDraft.yaw = Math.atan2(p[1] - goalDraft.y, p[0] - goalDraft.x);
    drawNavigation();
  });
  canvas.addEventListener('pointerup', async () => {
    if (!goalDraft) return;
    const goal = goalDraft;
    start = null;
    const body = { x: goal.x, y: goal.y };
    if (goal.yaw !== null) body.yaw = goal.yaw;
    await api('POST', '/api/goal', body);
    goalDraft = null;
    drawNavigation();
  });
}

// ----------------------------------------------------------------------------- start

async function start() {
  $('stop').addEventListener('click', () => api('POST', '/api/stop'));  // needs no login
  $('login-form').addEventListener('submit', async (e) => {
    e.preventDefault();
    const key = $('login-key').value.trim();
    $('login-key').value = '';
    if (await login({ key })) await loadAndConnect();
  });
  holdForLoginCode();
  $('pair').addEventListener('click', async () => {
    const r = await api('POST', '/api/pair');
    if (!r) return;
    $('pair-code').textContent = r.code;
    $('pair-expiry').textContent = `valid ${Math.round(r.expires_in_s / 60)} minutes, once`;
    $('pair-qr').src = r.qr;
    $('pair-qr').hidden = !r.qr;
  });
  $('calibrate').addEventListener('click', () => {
    const method = document.querySelector('input[name="method"]:checked').value;
    api('POST', '/api/calibration', { method });
  });
  $('cancel-calibration').addEventListener('click', () => api('DELETE', '/api/calibration'));
  $('align').addEventListener('click', async () => {
    if (!guess) return;
    const r = await api('POST', '/api/alignment', { x: guess.x, y: guess.y, yaw: guess.yaw });
    if (r) guess = null;  // the next state puts the guess on the aligned robot
  });
  $('accept-alignment').addEventListener('click', () => { location.hash = '#navigation'; });
  $('nav-follow').addEventListener('change', () => {
    if (!$('nav-follow').checked) navView.setZoom(1);
    update();
  });
  for (const [view, id] of [[alignView, 'align'], [navView, 'nav']]) {
    $(`${id}-zoom-in`).addEventListener('click', () => view.setZoom(view.zoom * 1.5));
    $(`${id}-zoom-out`).addEventListener('click', () => view.setZoom(view.zoom / 1.5));
  }
  dragOnAlignment();
  tapOnNavigation();
  window.addEventListener('hashchange', () => {
    const credential = takeCredentialFromHash();
    if (credential) login(credential).then((ok) => ok && loadAndConnect());
    showTab();
  });
  window.addEventListener('resize', update);

  const credential = takeCredentialFromHash();
  showTab();
  if (credential) {
    if (await login(credential)) await loadAndConnect();
    return;
  }
  const probe = await fetch('/api/state').catch(() => null);
  if (probe && probe.status === 401) return showLogin('');
  await loadAndConnect();
}

/// After a login: the map, then the live state.
let polling = false;
async function loadAndConnect() {
  if (!polling) {
    polling = true;
    pollObstacles();
  }
  map = await api('GET', '/api/map');
  if (map) {
    const url = map.image;
    map.image = new Image();
    map.image.onload = () => {
      map.bounds = knownBounds(map.image);
      update();
    };
    map.image.src = url;
  }
  connectEvents();
  showTab();
}

// For tests and the browser console: where a map point is on screen, and the state.
window.holonav = {
  state: () => state,
  handle: () => handlePosition(),
  toClient: (canvasId, x, y) => (canvasId === 'align-map' ? alignView : navView).toClient(x, y),
};

start();
