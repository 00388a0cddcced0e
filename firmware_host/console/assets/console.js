// procam diagnostics console: draws everything from the JSON API (docs/console.md) with canvas
// and SVG, no libraries. The token, when the unit has one, comes from the page address
// (?token=...) and travels only in the Authorization header, pictures included (fetched as blobs).
'use strict';

const params = new URLSearchParams(location.search);
const token = params.get('token') || '';
const ROLE_COLOURS = {
  display: '#9e9e9e', pattern: '#1565c0', complement: '#64b5f6', white: '#fdd835',
  black: '#212121', dark: '#4e342e',
};
const COUNTERS = [
  ['overruns', '#c62828'], ['slips', '#ef6c00'], ['invalidated', '#6a1b9a'],
  ['dropped_frames', '#1565c0'], ['usb_errors', '#2e7d32'],
];
const state = { status: null, plan: null, drawn: {} };

function headers(extra) {
  const h = Object.assign({}, extra || {});
  if (token) h.Authorization = 'Bearer ' + token;
  return h;
}

async function getJson(path) {
  const r = await fetch(path, { headers: headers(), cache: 'no-store' });
  const body = await r.json();
  if (!r.ok) throw new Error(path + ': ' + (body.error || r.status));
  return body;
}

function el(tag, attrs, text) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

function svgEl(tag, attrs) {
  const e = document.createElementNS('http://www.w3.org/2000/svg', tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  return e;
}

function markDrawn(what) {
  state.drawn[what] = true;
  const needed = ['status', 'plan', 'latency', 'tasks', 'counters', 'residuals', 'pictures'];
  if (needed.every((k) => state.drawn[k])) document.body.dataset.ready = '1';
}

// --- status -------------------------------------------------------------------------------
function drawStatus(s) {
  state.status = s;
  document.getElementById('unit').textContent = s.unit;
  document.getElementById('mode').textContent = s.mode;
  const lock = s.frame_lock;
  const rows = [
    ['mode', s.mode], ['progress', s.progress || '-'],
    ['uptime', s.uptime_s.toFixed(1) + ' s'], ['frames', s.frames],
    ['frame lock', lock.state], ['phase error', lock.phase_error_us.toFixed(1) + ' us'],
    ['lock period', lock.period_us ? lock.period_us.toFixed(3) + ' us' : '-'],
    ['projectors', s.projectors.join(', ')], ['cameras', s.cameras.join(', ')],
  ];
  for (const b of s.backends) rows.push([b.device, b.backend]);
  const tbody = document.querySelector('#status tbody');
  tbody.replaceChildren(...rows.map(([k, v]) => {
    const tr = el('tr');
    tr.append(el('th', {}, k), el('td', {}, String(v)));
    return tr;
  }));
  document.getElementById('errors').replaceChildren(...s.errors.map((e) => el('li', {}, e)));
  const health = document.getElementById('health');
  const bad = s.errors.length > 0;
  health.textContent = bad ? s.errors.length + ' problem(s)' : 'healthy';
  // Locked to the projector, or free-running by design (no frame-start line wired): fine.
  // Unlocked or in holdover while a line is wired: the triggers may drift out of their slots.
  const lockOk = lock.state === 'locked' || lock.state === 'free-running';
  health.className = 'badge ' + (bad ? 'bad' : lockOk ? 'ok' : 'warn');
  if (!bad && !lockOk) health.textContent = 'frame lock ' + lock.state;
  const sel = document.getElementById('projector');
  if (sel.options.length !== s.projectors.length) {
    sel.replaceChildren(...s.projectors.map((p, i) => el('option', { value: i }, i + ': ' + p)));
  }
  markDrawn('status');
}

// --- slot plan timeline -------------------------------------------------------------------
function drawPlan() {
  const plan = state.plan;
  if (!plan) return;
  const input = document.getElementById('plan-frame');
  input.max = plan.frames.length - 1;
  const f = Math.min(Math.max(0, Number(input.value) || 0), plan.frames.length - 1);
  const frame = plan.frames[f];
  document.getElementById('plan-kind').textContent =
    plan.kind + ', ' + plan.frames.length + ' frame(s) a cycle, ' + plan.slots_per_frame +
    ' slots of ' + (plan.frame_period_us / plan.slots_per_frame).toFixed(1) + ' us';
  const svg = document.getElementById('timeline');
  const left = 110, width = 840, rowH = 22;
  const rows = plan.projectors + plan.cameras;
  const height = 30 + rows * (rowH + 4);
  svg.setAttribute('height', height);
  svg.replaceChildren();
  const x = (us) => left + (us / plan.frame_period_us) * width;
  let cells = 0, marks = 0;
  frame.projectors.forEach((slots, p) => {
    const y = 20 + p * (rowH + 4);
    svg.append(Object.assign(svgEl('text', { x: 2, y: y + 15, 'font-size': 12 }), { textContent: 'projector ' + p }));
    slots.forEach((s, k) => {
      const r = svgEl('rect', {
        x: x(plan.slot_start_us[k]), y, height: rowH,
        width: Math.max(1, x(plan.slot_start_us[k + 1]) - x(plan.slot_start_us[k]) - 1),
        fill: ROLE_COLOURS[s.role] || '#f0f', class: 'slot', 'data-role': s.role,
      });
      const t = svgEl('title');
      t.textContent = 'slot ' + k + ': ' + s.role + (s.index >= 0 ? ' ' + s.index : '') + ' ' + s.leds;
      r.append(t);
      svg.append(r);
      cells++;
    });
  });
  for (let c = 0; c < plan.cameras; c++) {
    const y = 20 + (plan.projectors + c) * (rowH + 4);
    svg.append(Object.assign(svgEl('text', { x: 2, y: y + 15, 'font-size': 12 }), { textContent: 'camera ' + c }));
    svg.append(svgEl('line', { x1: left, x2: left + width, y1: y + rowH / 2, y2: y + rowH / 2, stroke: '#bbb' }));
  }
  for (const t of frame.triggers) {
    const y = 20 + (plan.projectors + t.camera) * (rowH + 4);
    const t0 = plan.slot_start_us[t.slot] + t.offset_us;
    const exp = svgEl('rect', {
      x: x(t0), y: y + 3, height: rowH - 6, width: Math.max(2, x(t0 + t.exposure_us) - x(t0)),
      fill: '#e53935', class: 'exposure',
    });
    const title = svgEl('title');
    title.textContent = 'camera ' + t.camera + ' sees projector ' + t.projector + ': slot ' + t.slot +
      ', trigger +' + t.offset_us + ' us, exposure ' + t.exposure_us + ' us';
    exp.append(title);
    const ty = 20 + t.projector * (rowH + 4);
    svg.append(exp, svgEl('line', { x1: x(t0), x2: x(t0), y1: ty, y2: y + rowH, stroke: '#e53935', 'stroke-width': 2, class: 'trigger' }));
    marks++;
  }
  for (let k = 0; k <= plan.slots_per_frame; k += 4) {
    const tx = svgEl('text', { x: x(plan.slot_start_us[k]), y: 14, 'font-size': 10 });
    tx.textContent = k;
    svg.append(tx);
  }
  svg.dataset.cells = cells;
  svg.dataset.triggers = marks;
  svg.dataset.frame = f;
  const legend = document.getElementById('plan-legend');
  legend.replaceChildren(...Object.entries(ROLE_COLOURS).flatMap(([r, c]) => [
    el('span', { class: 'swatch', style: 'background:' + c }), document.createTextNode(r)]));
  markDrawn('plan');
}

// --- plots --------------------------------------------------------------------------------
function axes(ctx, w, h, pad) {
  ctx.clearRect(0, 0, w, h);
  ctx.strokeStyle = '#888';
  ctx.beginPath();
  ctx.moveTo(pad, 4); ctx.lineTo(pad, h - pad); ctx.lineTo(w - 4, h - pad);
  ctx.stroke();
  ctx.fillStyle = '#333';
  ctx.font = '11px sans-serif';
}

function drawLatency(l) {
  const c = document.getElementById('latency');
  const ctx = c.getContext('2d');
  const w = c.width, h = c.height, pad = 30;
  axes(ctx, w, h, pad);
  document.getElementById('latency-figures').textContent =
    'n=' + l.count + ' min ' + l.min_us.toFixed(1) + ' avg ' + l.avg_us.toFixed(1) + ' p99 ' +
    l.p99_us.toFixed(0) + ' max ' + l.max_us.toFixed(1) + ' us';
  const maxUs = Math.max(1, l.max_us, ...l.buckets.map((b) => b[0] + 1));
  const maxLog = Math.log10(1 + Math.max(1, ...l.buckets.map((b) => b[1])));
  const x = (us) => pad + (us / maxUs) * (w - pad - 8);
  ctx.fillStyle = '#1565c0';
  for (const [us, n] of l.buckets) {
    const bh = (Math.log10(1 + n) / maxLog) * (h - pad - 8);
    ctx.fillRect(x(us), h - pad - bh, Math.max(1, x(us + 1) - x(us)), bh);
  }
  const mark = (us, colour, label) => {
    ctx.strokeStyle = colour; ctx.fillStyle = colour;
    ctx.beginPath(); ctx.moveTo(x(us), 4); ctx.lineTo(x(us), h - pad); ctx.stroke();
    ctx.fillText(label, Math.min(x(us) + 2, w - 60), 14 + (label.startsWith('max') ? 12 : 0));
  };
  mark(l.p99_us, '#ef6c00', 'p99 ' + l.p99_us.toFixed(0));
  mark(l.max_us, '#c62828', 'max ' + l.max_us.toFixed(0));
  ctx.fillStyle = '#333';
  ctx.fillText('0', pad, h - pad + 12);
  ctx.fillText(maxUs.toFixed(0) + ' us', w - 50, h - pad + 12);
  ctx.fillText('log count', 2, 12);
  c.dataset.bars = l.buckets.length;
  c.dataset.p99 = l.p99_us;
  c.dataset.max = l.max_us;
  markDrawn('latency');
}

function drawTasks(doc) {
  const c = document.getElementById('tasks');
  const ctx = c.getContext('2d');
  const w = c.width, h = c.height, pad = 80;
  const tasks = doc.tasks;
  ctx.clearRect(0, 0, w, h);
  ctx.font = '11px sans-serif';
  const maxUs = Math.max(1, ...tasks.map((t) => Math.max(t.budget_us, t.max_us)));
  const rowH = Math.min(26, (h - 16) / Math.max(1, tasks.length));
  const x = (us) => pad + (us / maxUs) * (w - pad - 10);
  tasks.forEach((t, i) => {
    const y = 4 + i * rowH;
    ctx.fillStyle = '#333';
    ctx.fillText(t.name, 2, y + rowH * 0.6);
    ctx.fillStyle = '#cfd8dc';
    ctx.fillRect(pad, y, x(t.budget_us) - pad, rowH - 6);   // the budget
    ctx.fillStyle = t.max_us > t.budget_us ? '#c62828' : '#2e7d32';
    ctx.fillRect(pad, y + 3, x(t.mean_us) - pad, rowH - 12); // mean run time
    ctx.fillStyle = '#000';
    ctx.fillRect(x(t.max_us) - 1, y, 2, rowH - 6);           // worst run
    ctx.fillStyle = '#1565c0';
    ctx.fillRect(x(t.p99_us) - 1, y, 2, rowH - 6);           // 99th percentile
    if (t.overruns || t.slips) {
      ctx.fillStyle = '#c62828';
      ctx.fillText(t.overruns + ' over, ' + t.slips + ' slip', x(t.budget_us) + 4, y + rowH * 0.6);
    }
  });
  ctx.fillStyle = '#333';
  ctx.fillText('grey: budget, bar: mean, blue tick: p99, black tick: max (' + maxUs.toFixed(0) + ' us full scale)', pad, h - 2);
  c.dataset.tasks = tasks.length;
  markDrawn('tasks');
}

function drawCounters(doc) {
  const c = document.getElementById('counters');
  const ctx = c.getContext('2d');
  const w = c.width, h = c.height, pad = 30;
  axes(ctx, w, h, pad);
  const s = doc.samples;
  const legend = document.getElementById('counters-legend');
  if (s.length > 0) {
    const t0 = s[0].t_s, t1 = Math.max(t0 + 1e-6, s[s.length - 1].t_s);
    const top = Math.max(1, ...s.flatMap((p) => COUNTERS.map(([k]) => p[k])));
    const x = (t) => pad + ((t - t0) / (t1 - t0)) * (w - pad - 8);
    const y = (v) => h - pad - (v / top) * (h - pad - 8);
    for (const [k, colour] of COUNTERS) {
      ctx.strokeStyle = colour;
      ctx.beginPath();
      s.forEach((p, i) => (i ? ctx.lineTo(x(p.t_s), y(p[k])) : ctx.moveTo(x(p.t_s), y(p[k]))));
      ctx.stroke();
    }
    ctx.fillStyle = '#333';
    ctx.fillText(top.toFixed(0), 2, 12);
    ctx.fillText(t0.toFixed(0) + ' s', pad, h - pad + 12);
    ctx.fillText(t1.toFixed(0) + ' s', w - 40, h - pad + 12);
    const last = s[s.length - 1];
    legend.replaceChildren(...COUNTERS.flatMap(([k, col]) => [
      el('span', { class: 'swatch', style: 'background:' + col }), document.createTextNode(k + ' ' + last[k])]));
  }
  c.dataset.samples = s.length;
  markDrawn('counters');
}

function drawResiduals(doc) {
  const c = document.getElementById('residuals');
  const ctx = c.getContext('2d');
  const w = c.width, h = c.height, pad = 30;
  axes(ctx, w, h, pad);
  const v = doc.views;
  if (v.length === 0) ctx.fillText('not calibrated yet', pad + 10, h / 2);
  const top = Math.max(0.5, ...v.map((r) => r.max_px));
  const bw = (w - pad - 10) / Math.max(1, v.length);
  v.forEach((r, i) => {
    const bx = pad + i * bw + 2;
    const bh = (r.rms_px / top) * (h - pad - 8);
    ctx.fillStyle = r.rms_px > 1 ? '#c62828' : '#2e7d32';
    ctx.fillRect(bx, h - pad - bh, bw - 4, bh);
    ctx.fillStyle = '#000';
    ctx.fillRect(bx, h - pad - (r.max_px / top) * (h - pad - 8), bw - 4, 2);
    ctx.save(); ctx.translate(bx + bw / 2, h - 2); ctx.rotate(-0.3);
    ctx.fillText(r.view, 0, 0); ctx.restore();
  });
  ctx.fillStyle = '#333';
  ctx.fillText(top.toFixed(2) + ' px (bar: rms, line: max)', pad + 4, 12);
  c.dataset.views = v.length;
  markDrawn('residuals');
}

// --- pictures -----------------------------------------------------------------------------
async function loadPicture(img, box, path) {
  try {
    const r = await fetch(path, { headers: headers(), cache: 'no-store' });
    if (!r.ok) {
      const body = await r.json().catch(() => ({}));
      box.querySelector('.none').textContent = body.error || ('HTTP ' + r.status);
      box.dataset.state = 'none';
      img.hidden = true;
      box.querySelector('.none').hidden = false;
      return;
    }
    const url = URL.createObjectURL(await r.blob());
    await new Promise((resolve) => {
      img.onload = resolve;
      img.onerror = resolve;
      if (img.src) URL.revokeObjectURL(img.src);
      img.src = url;
    });
    box.dataset.state = img.naturalWidth > 0 ? 'loaded' : 'broken';
    img.hidden = false;
    box.querySelector('.none').hidden = true;
  } catch (e) {
    box.dataset.state = 'error';
  }
}

async function drawPictures() {
  const s = state.status;
  if (!s) return;
  const holder = document.getElementById('pictures');
  const wanted = [];
  s.cameras.forEach((name, i) => {
    wanted.push(['capture', i, 'last capture, ' + name], ['columns', i, 'decoded columns, ' + name],
      ['depth', i, 'depth, ' + name]);
  });
  s.projectors.forEach((name, i) => {
    wanted.push(['coverage', i, 'coverage, ' + name], ['blend', i, 'blend mask, ' + name]);
  });
  // The viewer's desired image: only a unit that displays content (procamd --mode run) has one.
  if (s.viewer) wanted.push(['view', 0, "viewer's view"]);
  const jobs = wanted.map(([kind, i, caption]) => {
    const id = 'pic-' + kind + '-' + i;
    let box = document.getElementById(id);
    if (!box) {
      box = el('figure', { id });
      box.append(el('img', { alt: caption, hidden: '' }), el('div', { class: 'none' }, 'loading'),
        el('figcaption', {}, caption));
      holder.append(box);
    }
    return loadPicture(box.querySelector('img'), box, '/api/image/' + kind + '/' + i);
  });
  await Promise.all(jobs);
  markDrawn('pictures');
}

// --- actions ------------------------------------------------------------------------------
async function doAction(action, extra) {
  const who = document.getElementById('who').value.trim() || params.get('who') || '';
  const out = document.getElementById('action-result');
  const body = Object.assign({ action, who }, extra || {});
  try {
    const r = await fetch('/api/action', {
      method: 'POST', headers: headers({ 'Content-Type': 'application/json' }),
      body: JSON.stringify(body),
    });
    const answer = await r.json();
    out.className = r.ok ? 'ok' : 'err';
    out.textContent = r.ok ? action + ': done (logged for ' + who + ')' : answer.error;
    out.dataset.status = r.status;
    out.dataset.action = action;
  } catch (e) {
    out.className = 'err';
    out.textContent = action + ': ' + e.message;
  }
  refreshLog();
}

function setUpActions() {
  document.getElementById('token-note').textContent = token
    ? 'Actions are enabled with the token from this page\'s address.'
    : 'Read-only: open this page as /?token=TOKEN to use the actions.';
  const buttons = document.getElementById('pattern-buttons');
  getJson('/api/patterns').then((doc) => {
    buttons.replaceChildren(...doc.patterns.map((p) => {
      const b = el('button', { 'data-pattern': p }, p === 'none' ? 'normal display' : p);
      b.onclick = () => doAction('test_pattern', {
        projector: Number(document.getElementById('projector').value), pattern: p });
      return b;
    }));
  });
  for (const b of document.querySelectorAll('button[data-action]')) {
    b.onclick = () => doAction(b.dataset.action);
  }
}

async function refreshLog() {
  try {
    const doc = await getJson('/api/actions');
    document.querySelector('#action-log tbody').replaceChildren(...doc.actions.slice().reverse().map((a) => {
      const tr = el('tr');
      const what = a.action + (a.args.pattern ? ' ' + a.args.pattern + ' on ' + a.args.projector : '');
      for (const v of [a.time_utc, a.frame, a.who, a.from, what, a.result]) tr.append(el('td', {}, String(v)));
      return tr;
    }));
  } catch (e) { /* shown by the status refresh */ }
}

// A scripted check (and a bookmark for a technician) may name one action in the address:
// #action=test_pattern&projector=1&pattern=grid (&who= from the query). It goes through the same
// path as the buttons, so it still needs the token.
function actionFromAddress() {
  const h = new URLSearchParams(location.hash.slice(1));
  const action = h.get('action');
  if (!action) return;
  const extra = {};
  if (h.has('projector')) extra.projector = Number(h.get('projector'));
  if (h.has('pattern')) extra.pattern = h.get('pattern');
  doAction(action, extra);
}

// --- refresh loop -------------------------------------------------------------------------
async function refresh() {
  try {
    const [s, l, t, c, r] = await Promise.all(['/api/status', '/api/latency', '/api/tasks',
      '/api/counters', '/api/residuals'].map(getJson));
    drawStatus(s); drawLatency(l); drawTasks(t); drawCounters(c); drawResiduals(r);
  } catch (e) {
    const health = document.getElementById('health');
    health.textContent = 'no answer: ' + e.message;
    health.className = 'badge bad';
  }
}

async function start() {
  setUpActions();
  document.getElementById('plan-frame').onchange = drawPlan;
  await refresh();
  try { state.plan = await getJson('/api/plan'); } catch (e) { /* retried below */ }
  // Start on the first frame of the cycle with a trigger in it: the interesting one.
  if (state.plan) {
    const first = state.plan.frames.findIndex((f) => f.triggers.length > 0);
    document.getElementById('plan-frame').value = Math.max(0, first);
  }
  drawPlan();
  await drawPictures();
  refreshLog();
  actionFromAddress();
  setInterval(refresh, 1000);
  setInterval(drawPictures, 5000);
}

start();
