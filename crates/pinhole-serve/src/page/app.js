// The page of `pinhole serve`: the controls are generated from the
// server's settings table (/api/settings); frames come over a WebSocket
// (/ws) as raw RGB, the latest request winning; the ray tracer's coarse
// frame first, then its bands at full resolution.

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
// The most pixels the page asks for (device pixels, capped).
const MAX_PIXELS = 1920 * 1080;

const state = {
  camera: { eye: [0, 0, 5], target: [0, 0, 0], up: [0, 1, 0], fov: 40 },
  home: null,
  settings: {},
  view: 'color',
  overlay: false,
  size: [960, 540],
  nextId: 1,
};

// What the tests read: the last frame's header, counts, times.
const viewer = {
  state,
  last: null,
  frames: 0,
  complete: 0,
  errors: [],
  sentAt: new Map(),
  firstFrameMs: new Map(),
  doneMs: new Map(),
  table: null,
  request: () => request(),
};
window.pinholeViewer = viewer;

function showError(text) {
  const box = $('error');
  box.textContent = text;
  box.hidden = !text;
  if (text) viewer.errors.push(text);
}

async function getJson(url, options) {
  const r = await fetch(url, options);
  const body = await r.json().catch(() => ({ error: `${r.status} ${r.statusText}` }));
  if (!r.ok) throw new Error(body.error || `${r.status}`);
  return body;
}

// ---- vectors ----
const sub = (a, b) => a.map((x, i) => x - b[i]);
const add = (a, b) => a.map((x, i) => x + b[i]);
const scale = (a, s) => a.map((x) => x * s);
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const len = (a) => Math.hypot(...a);
const norm = (a) => scale(a, 1 / (len(a) || 1));
const rotate = (v, axis, angle) => {
  // Rodrigues' rotation of v about a unit axis.
  const c = Math.cos(angle), s = Math.sin(angle);
  return add(add(scale(v, c), scale(cross(axis, v), s)), scale(axis, dot(axis, v) * (1 - c)));
};

// ---- camera ----
function orbit(dx, dy) {
  const c = state.camera;
  const up = norm(c.up);
  let off = sub(c.eye, c.target);
  off = rotate(off, up, -dx * 0.01);
  const right = norm(cross(up, off));
  const next = rotate(off, right, -dy * 0.01);
  // Stop short of the poles, where up and the view direction meet.
  if (Math.abs(dot(norm(next), up)) < 0.995) off = next;
  c.eye = add(c.target, off);
}

function pan(dx, dy) {
  const c = state.camera;
  const off = sub(c.eye, c.target);
  const dist = len(off);
  const forward = norm(scale(off, -1));
  const right = norm(cross(forward, c.up));
  const up = cross(right, forward);
  const perPixel = (2 * dist * Math.tan((c.fov * Math.PI) / 360)) / state.size[1];
  const move = add(scale(right, -dx * perPixel), scale(up, dy * perPixel));
  c.eye = add(c.eye, move);
  c.target = add(c.target, move);
}

function zoom(factor) {
  const c = state.camera;
  c.eye = add(c.target, scale(sub(c.eye, c.target), factor));
}

const fmt = (v) => v.map((x) => +x.toFixed(4)).join(',');
function showCamera() {
  const c = state.camera;
  $('eye').value = fmt(c.eye);
  $('target').value = fmt(c.target);
  $('up').value = fmt(c.up);
  $('fov').value = String(+c.fov.toFixed(3));
}

function readCamera() {
  const vec = (id) => {
    const v = $(id).value.split(',').map(Number);
    if (v.length !== 3 || v.some((x) => !Number.isFinite(x))) throw new Error(`${id}: expects x,y,z`);
    return v;
  };
  try {
    const fov = Number($('fov').value);
    if (!(fov > 0 && fov < 180)) throw new Error('fov: expects a number in (0, 180)');
    state.camera = { eye: vec('eye'), target: vec('target'), up: vec('up'), fov };
    showError('');
    request();
  } catch (e) {
    showError(e.message);
  }
}

// ---- size ----
function fitSize() {
  const forced = params.get('size');
  if (forced) {
    const [w, h] = forced.split('x').map(Number);
    state.size = [w, h];
  } else {
    const stage = $('stage');
    const dpr = window.devicePixelRatio || 1;
    let w = Math.max(1, Math.round(stage.clientWidth * dpr));
    let h = Math.max(1, Math.round(stage.clientHeight * dpr));
    const over = Math.sqrt((w * h) / MAX_PIXELS);
    if (over > 1) {
      w = Math.max(1, Math.floor(w / over));
      h = Math.max(1, Math.floor(h / over));
    }
    state.size = [w, h];
  }
  for (const c of [$('frame'), $('wire')]) {
    c.width = state.size[0];
    c.height = state.size[1];
  }
}

// ---- frames ----
let socket = null;
let pending = null;
function connect() {
  socket = new WebSocket(`ws://${location.host}/ws`);
  socket.binaryType = 'arraybuffer';
  socket.onopen = () => {
    if (pending) socket.send(pending);
  };
  socket.onmessage = (e) => (typeof e.data === 'string' ? onText(e.data) : onFrame(e.data));
  socket.onclose = () => setTimeout(connect, 500);
}

function request() {
  const id = state.nextId++;
  const message = JSON.stringify({
    id,
    camera: state.camera,
    width: state.size[0],
    height: state.size[1],
    settings: state.settings,
    view: state.view,
    overlay: state.overlay,
  });
  viewer.sentAt.set(id, performance.now());
  viewer.latestId = id;
  pending = message;
  if (socket && socket.readyState === WebSocket.OPEN) socket.send(message);
  return id;
}

function onText(text) {
  const m = JSON.parse(text);
  if (m.error) {
    showError(m.error);
    viewer.last = { id: m.id, error: m.error, status: m.status };
    viewer.complete += 1;
  }
}

function onFrame(buffer) {
  const n = new DataView(buffer).getUint32(0, true);
  const header = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, 4, n)));
  const rgb = new Uint8Array(buffer, 4 + n);
  const now = performance.now();
  const sent = viewer.sentAt.get(header.id);
  if (sent !== undefined && !viewer.firstFrameMs.has(header.id)) viewer.firstFrameMs.set(header.id, now - sent);
  const { width, height } = header;
  const image = new ImageData(width, header.kind.endsWith('tile') ? header.rect[3] : height);
  const px = image.data;
  for (let i = 0, j = 0; i < rgb.length; i += 3, j += 4) {
    px[j] = rgb[i];
    px[j + 1] = rgb[i + 1];
    px[j + 2] = rgb[i + 2];
    px[j + 3] = 255;
  }
  const ctx = $('frame').getContext('2d');
  if (header.kind === 'coarse') {
    // A quarter of each side, shown scaled up without smoothing.
    createImageBitmap(image).then((bitmap) => {
      if (viewer.last && viewer.last.id === header.id && viewer.last.kind !== 'coarse') return;
      ctx.imageSmoothingEnabled = false;
      ctx.drawImage(bitmap, 0, 0, state.size[0], state.size[1]);
    });
  } else {
    ctx.putImageData(image, header.rect[0], header.rect[1]);
  }
  viewer.last = header;
  viewer.frames += 1;
  const done = header.kind === 'frame' || header.kind === 'last_tile';
  if (done) {
    viewer.complete += 1;
    if (sent !== undefined) viewer.doneMs.set(header.id, now - sent);
    showError('');
    drawWire(header);
    $('stats').textContent = header.stats;
  }
  $('status').textContent = `${state.size[0]}×${state.size[1]} · ${header.triangles} triangles · ${header.kind} ${header.ms.toFixed(1)} ms server`;
}

function drawWire(header) {
  const c = $('wire');
  const ctx = c.getContext('2d');
  ctx.clearRect(0, 0, c.width, c.height);
  const s = header.wireframe;
  if (!state.overlay || !s) return;
  ctx.strokeStyle = '#ffd400';
  ctx.lineWidth = 1;
  ctx.beginPath();
  for (let i = 0; i < s.length; i += 4) {
    ctx.moveTo(s[i], s[i + 1]);
    ctx.lineTo(s[i + 2], s[i + 3]);
  }
  ctx.stroke();
}

// ---- pointer and touch ----
function pointerControls() {
  const stage = $('stage');
  const pointers = new Map();
  let pinch = null;
  stage.addEventListener('contextmenu', (e) => e.preventDefault());
  stage.addEventListener('pointerdown', (e) => {
    stage.setPointerCapture(e.pointerId);
    pointers.set(e.pointerId, { x: e.clientX, y: e.clientY, button: e.button, shift: e.shiftKey });
    pinch = null;
  });
  const end = (e) => {
    pointers.delete(e.pointerId);
    pinch = null;
  };
  stage.addEventListener('pointerup', end);
  stage.addEventListener('pointercancel', end);
  stage.addEventListener('pointermove', (e) => {
    const p = pointers.get(e.pointerId);
    if (!p) return;
    const dpr = state.size[1] / Math.max(1, stage.clientHeight);
    const dx = e.clientX - p.x, dy = e.clientY - p.y;
    p.x = e.clientX;
    p.y = e.clientY;
    if (pointers.size === 2) {
      const [a, b] = [...pointers.values()];
      const d = Math.hypot(a.x - b.x, a.y - b.y);
      const mid = [(a.x + b.x) / 2, (a.y + b.y) / 2];
      if (pinch) {
        zoom(pinch.d / Math.max(d, 1));
        pan((mid[0] - pinch.mid[0]) * dpr, (mid[1] - pinch.mid[1]) * dpr);
      }
      pinch = { d, mid };
    } else if (p.button === 2 || p.shift || e.shiftKey) {
      pan(dx * dpr, dy * dpr);
    } else {
      orbit(dx, dy);
    }
    showCamera();
    request();
  });
  stage.addEventListener('wheel', (e) => {
    e.preventDefault();
    zoom(Math.exp(e.deltaY * 0.001));
    showCamera();
    request();
  }, { passive: false });
}

// ---- settings, generated from the table ----
function settingControls(table) {
  const box = $('settings');
  box.textContent = '';
  for (const s of table.settings) {
    const row = document.createElement('label');
    row.className = 'setting';
    row.dataset.usedBy = s.used_by;
    row.title = `${s.flag}: ${s.help} (${s.accepts}; default ${s.default}; read by ${s.used_by})`;
    const name = document.createElement('span');
    name.textContent = s.name;
    row.append(name);
    let control;
    if (s.values.length) {
      control = document.createElement('select');
      const def = document.createElement('option');
      def.value = '';
      def.textContent = `(default: ${s.default})`;
      control.append(def);
      for (const v of s.values) {
        const o = document.createElement('option');
        o.value = v;
        o.textContent = v;
        control.append(o);
      }
    } else {
      control = document.createElement('input');
      control.placeholder = s.default;
    }
    control.id = `setting-${s.name}`;
    control.dataset.setting = s.name;
    control.addEventListener('change', () => {
      const v = control.value.trim();
      if (v === '') delete state.settings[s.name];
      else state.settings[s.name] = v;
      markUnused();
      request();
    });
    row.append(control);
    box.append(row);
  }
  markUnused();
}

function markUnused() {
  const renderer = state.settings.renderer || 'raster';
  for (const row of document.querySelectorAll('.setting')) {
    const used = row.dataset.usedBy === 'both' || row.dataset.usedBy === renderer;
    row.classList.toggle('unused', !used);
  }
}

// ---- models ----
async function showScene(described) {
  $('model-name').textContent = `${described.name} (${described.triangles} triangles)`;
  const c = described.camera;
  if (c.eye && c.target) {
    state.home = { eye: c.eye, target: c.target, up: c.up, fov: c.fov };
    state.camera = structuredClone(state.home);
  }
  if (described.warnings && described.warnings.length) showError(`warnings: ${described.warnings.join('; ')}`);
  else showError('');
  showCamera();
  request();
}

async function openWith(url, options) {
  try {
    await showScene(await getJson(url, options));
  } catch (e) {
    showError(e.message);
  }
}

async function upload(file) {
  if (viewer.maxUpload && file.size > viewer.maxUpload) {
    showError(`${file.name}: ${file.size} bytes is over the upload cap of ${viewer.maxUpload} bytes`);
    return;
  }
  await openWith(`/api/upload?name=${encodeURIComponent(file.name)}`, { method: 'POST', body: file });
  viewer.uploads = (viewer.uploads || 0) + 1;
}

async function modelControls() {
  const list = await getJson('/api/models');
  viewer.maxUpload = list.max_upload;
  $('upload-cap').textContent = `uploads up to ${(list.max_upload / 2 ** 20).toFixed(0)} MiB`;
  const addOptions = (select, values) => {
    for (const v of values) {
      const o = document.createElement('option');
      o.value = v;
      o.textContent = v;
      select.append(o);
    }
  };
  const models = $('models');
  addOptions(models, list.models);
  models.disabled = !list.folder;
  models.addEventListener('change', () => {
    if (models.value) openWith(`/api/open?name=${encodeURIComponent(models.value)}`, { method: 'POST' });
  });
  const builtins = $('builtins');
  addOptions(builtins, list.builtins);
  builtins.addEventListener('change', () =>
    openWith(`/api/builtin?name=${encodeURIComponent(builtins.value)}`, { method: 'POST' }));
  $('upload').addEventListener('change', (e) => e.target.files[0] && upload(e.target.files[0]));
  const drop = document.body;
  drop.addEventListener('dragover', (e) => {
    e.preventDefault();
    $('drop').classList.add('over');
  });
  drop.addEventListener('dragleave', () => $('drop').classList.remove('over'));
  drop.addEventListener('drop', (e) => {
    e.preventDefault();
    $('drop').classList.remove('over');
    const f = e.dataTransfer.files[0];
    if (f) upload(f);
  });
}

async function main() {
  fitSize();
  const table = await getJson('/api/settings');
  viewer.table = table;
  settingControls(table);
  pointerControls();
  for (const id of ['eye', 'target', 'up', 'fov']) $(id).addEventListener('change', readCamera);
  $('reset').addEventListener('click', () => {
    if (state.home) state.camera = structuredClone(state.home);
    showCamera();
    request();
  });
  $('view').addEventListener('change', () => {
    state.view = $('view').value;
    request();
  });
  $('overlay').addEventListener('change', () => {
    state.overlay = $('overlay').checked;
    request();
  });
  $('show-stats').addEventListener('change', () => ($('stats').hidden = !$('show-stats').checked));
  let resized = null;
  new ResizeObserver(() => {
    clearTimeout(resized);
    resized = setTimeout(() => {
      const before = state.size.join('x');
      fitSize();
      if (state.size.join('x') !== before) request();
    }, 100);
  }).observe($('stage'));
  await modelControls().catch((e) => showError(e.message));
  connect();
  await showScene(await getJson('/api/scene'));
  viewer.ready = true;
}

main().catch((e) => showError(e.message));
