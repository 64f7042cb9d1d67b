// glint-view's page: reads snapshots from /events (Server-Sent Events; /state polled if the
// stream fails) and draws them. Everything from the server is data: it is put into the page
// through textContent and SVG attributes only, never as HTML.
// A stream sends the whole snapshot first (and every few seconds), then updates that carry only
// the trails' new points, the series' new points and the heartbeat rows that changed
// (trail_new, series_new, health_changed): merged here into what was kept, so every drawing
// gets a whole snapshot, as /state gives it.
'use strict';

const SVG_NS = 'http://www.w3.org/2000/svg';
const SOURCE_NAMES = {1: 'uwb', 2: 'reflection', 3: 'marker', 4: 'fused'};  // relative_pose_t.SOURCE_*
const SOURCE_LETTERS = [[1, 'U'], [2, 'R'], [4, 'r'], [8, 'M']];  // relative_pose_t.SOURCE_BIT_*
const OBSERVER_COLOURS = ['#2566c8', '#c8258a', '#1f9a6a', '#c86a25', '#6a25c8', '#258ac8', '#8a8a25'];

const params = new URLSearchParams(window.location.search);
let chosenObserver = params.has('observer') ? Number(params.get('observer')) : null;
let latest = null;
let lastUpdateMs = 0;
const latencyLog = [];

function el(tag, attrs = {}, parent = null) {
  const e = tag.startsWith('svg:') ? document.createElementNS(SVG_NS, tag.slice(4)) : document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (parent) parent.appendChild(e);
  return e;
}
function text(parent, tag, value, attrs = {}) {
  const e = el(tag, attrs, parent);
  e.textContent = value;
  return e;
}
function fmt(v, digits = 2) { return (v === null || v === undefined || !isFinite(v)) ? '–' : Number(v).toFixed(digits); }
function sourcesText(bits) { return SOURCE_LETTERS.filter(([b]) => bits & b).map(([, l]) => l).join('') || '–'; }
function clear(node) { while (node.firstChild) node.removeChild(node.firstChild); }

// A view box mapping metres to the SVG's pixels: uniform scale, y (or z) up.
function fitBox(points, width, height, minSpanM) {
  let xs = points.map(p => p[0]), ys = points.map(p => p[1]);
  if (xs.length === 0) { xs = [0]; ys = [0]; }
  let x0 = Math.min(...xs), x1 = Math.max(...xs), y0 = Math.min(...ys), y1 = Math.max(...ys);
  const span = Math.max(x1 - x0, y1 - y0, minSpanM) * 1.15;
  const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
  const scale = Math.min(width, height) / span;
  return {
    scale,
    x: x => width / 2 + (x - cx) * scale,
    y: y => height / 2 - (y - cy) * scale,
  };
}

function chosen(snap) {
  const ids = snap.observers.map(o => o.id);
  if (chosenObserver === null || !ids.includes(chosenObserver)) return snap.observers[0] || null;
  return snap.observers.find(o => o.id === chosenObserver);
}

// Where observer o's estimate is drawn: in W with truth, else in L_obs around the origin.
function estimatePoint(e, withTruth) { return withTruth && e.p_W ? e.p_W : e.p_L; }

function drawGrid(svg, box, width, height) {
  const stepM = box.scale > 60 ? 1 : box.scale > 12 ? 5 : 20;
  const g = el('svg:g', {}, svg);
  const xMin = (0 - box.x(0)) / box.scale, xMax = (width - box.x(0)) / box.scale;
  for (let x = Math.ceil(xMin / stepM) * stepM; x <= xMax; x += stepM)
    el('svg:line', {class: 'axis', x1: box.x(x), x2: box.x(x), y1: 0, y2: height}, g);
  const yMax = (box.y(0) - 0) / box.scale, yMin = (box.y(0) - height) / box.scale;
  for (let y = Math.ceil(yMin / stepM) * stepM; y <= yMax; y += stepM)
    el('svg:line', {class: 'axis', y1: box.y(y), y2: box.y(y), x1: 0, x2: width}, g);
  text(g, 'svg:text', `grid ${stepM} m`, {class: 'axis-label', x: 6, y: height - 6});
}

function drawEllipse(parent, box, centre, ellipse, colour, flipSecond) {
  if (!ellipse) return;
  // SVG's y points down: an angle from x towards y (up) is drawn negated.
  const deg = -ellipse.angle * 180 / Math.PI * (flipSecond ? 1 : 1);
  el('svg:ellipse', {
    cx: box.x(centre[0]), cy: box.y(centre[1]),
    rx: Math.max(ellipse.a * box.scale, 1), ry: Math.max(ellipse.b * box.scale, 1),
    transform: `rotate(${deg} ${box.x(centre[0])} ${box.y(centre[1])})`,
    // A wide ellipse (a young or lost estimate) only as a faint dashed outline: twenty of them
    // filled would hide the swarm.
    ...(ellipse.a > 3
      ? {fill: 'none', stroke: colour, 'stroke-width': 1, 'stroke-opacity': 0.35, 'stroke-dasharray': '4 3'}
      : {fill: colour, 'fill-opacity': 0.12, stroke: colour, 'stroke-width': 1}),
  }, parent);
}

function drawMap(snap, obs) {
  const svg = document.getElementById('map');
  clear(svg);
  const W = 600, H = 600;
  const withTruth = snap.has_truth;
  const pts = [];
  for (const a of snap.aircraft) { pts.push(a.p); if (a.target) pts.push(a.target); }
  if (obs) for (const e of obs.estimates) if (e.primary) pts.push(estimatePoint(e, withTruth));
  if (!withTruth) pts.push([0, 0, 0]);
  const box = fitBox(pts, W, H, 4);
  drawGrid(svg, box, W, H);
  for (const s of document.querySelectorAll('.frame-name')) s.textContent = withTruth ? 'W' : `L${obs ? obs.id : ''}`;

  for (const a of snap.aircraft) {
    if (a.trail.length > 1)
      el('svg:polyline', {points: a.trail.map(p => `${box.x(p[0])},${box.y(p[1])}`).join(' '),
                          fill: 'none', stroke: '#99a', 'stroke-width': 1.2}, svg);
    if (a.target)
      el('svg:circle', {class: 'target', 'data-id': a.id, cx: box.x(a.target[0]), cy: box.y(a.target[1]), r: 9,
                        fill: 'none', stroke: '#888', 'stroke-dasharray': '3 3'}, svg);
  }
  if (obs) {
    const colour = OBSERVER_COLOURS[obs.id % OBSERVER_COLOURS.length];
    const origin = withTruth ? (snap.aircraft.find(a => a.id === obs.id) || {}).p : [0, 0, 0];
    for (const e of obs.estimates) {
      if (!e.primary) continue;  // one per target: the fused pose when there is one
      const p = estimatePoint(e, withTruth);
      const c = e.stale ? '#d89a00' : colour;
      const g = el('svg:g', {class: 'estimate', 'data-observer': obs.id, 'data-target': e.target,
                             'data-x': fmt(p[0], 3), 'data-y': fmt(p[1], 3), 'data-stale': e.stale}, svg);
      if (origin) el('svg:line', {x1: box.x(origin[0]), y1: box.y(origin[1]), x2: box.x(p[0]), y2: box.y(p[1]),
                                  stroke: c, 'stroke-opacity': 0.3}, g);
      drawEllipse(g, box, p, withTruth ? e.ellipse_W : e.ellipse_L, c);
      el('svg:rect', {x: box.x(p[0]) - 4, y: box.y(p[1]) - 4, width: 8, height: 8, fill: c,
                      transform: `rotate(45 ${box.x(p[0])} ${box.y(p[1])})`}, g);
      text(g, 'svg:text', `${e.target} ${sourcesText(e.sources)}${e.stale ? ' stale' : ''}`,
           {x: box.x(p[0]) + 7, y: box.y(p[1]) + 12, fill: c, 'font-size': 11});
    }
  }
  for (const a of snap.aircraft) {
    const lost = a.lost.length > 0;
    const g = el('svg:g', {class: 'aircraft', 'data-id': a.id, 'data-lost': lost}, svg);
    const x = box.x(a.p[0]), y = box.y(a.p[1]);
    const isObserver = obs && obs.id === a.id;
    el('svg:circle', {cx: x, cy: y, r: isObserver ? 8 : 6, fill: lost ? '#d62020' : '#1d2330',
                      stroke: isObserver ? OBSERVER_COLOURS[a.id % OBSERVER_COLOURS.length] : 'none', 'stroke-width': 3}, g);
    el('svg:line', {x1: x, y1: y, x2: x + 16 * Math.cos(a.yaw), y2: y - 16 * Math.sin(a.yaw),
                    stroke: lost ? '#d62020' : '#1d2330', 'stroke-width': 2}, g);
    text(g, 'svg:text', `${a.id}${a.id === snap.leader_id ? ' (leader)' : ''}${lost ? ' ' + a.lost.join(', ') : ''}`,
         {class: 'aircraft-label', x: x + 9, y: y - 8, fill: lost ? '#d62020' : '#1d2330'});
  }
  if (!withTruth && obs) text(svg, 'svg:text', `no truth: observer ${obs.id}'s frame, itself at the origin`,
                              {class: 'axis-label', x: 6, y: 14});
}

function drawSide(snap, obs) {
  const svg = document.getElementById('side');
  clear(svg);
  const W = 600, H = 260;
  const withTruth = snap.has_truth;
  const pts = snap.aircraft.map(a => [a.p[0], a.p[2]]);
  for (const a of snap.aircraft) if (a.target) pts.push([a.target[0], a.target[2]]);
  if (obs) for (const e of obs.estimates) if (e.primary) { const p = estimatePoint(e, withTruth); pts.push([p[0], p[2]]); }
  pts.push([pts.length ? pts[0][0] : 0, 0]);  // keep the floor in view
  const box = fitBox(pts, W, H, 3);
  drawGrid(svg, box, W, H);
  el('svg:line', {x1: 0, x2: W, y1: box.y(0), y2: box.y(0), stroke: '#7a6', 'stroke-width': 2}, svg);
  if (obs) {
    const colour = OBSERVER_COLOURS[obs.id % OBSERVER_COLOURS.length];
    for (const e of obs.estimates) {
      if (!e.primary) continue;
      const p = estimatePoint(e, withTruth), c = e.stale ? '#d89a00' : colour;
      const ell = withTruth ? e.ellipse_xz_W : (e.ellipse_L ? {a: e.ellipse_L.a, b: 2 * e.sigma_z, angle: 0} : null);
      drawEllipse(svg, box, [p[0], p[2]], ell, c);
      el('svg:rect', {x: box.x(p[0]) - 3, y: box.y(p[2]) - 3, width: 6, height: 6, fill: c}, svg);
    }
  }
  for (const a of snap.aircraft) {
    const lost = a.lost.length > 0;
    el('svg:circle', {class: 'aircraft-side', cx: box.x(a.p[0]), cy: box.y(a.p[2]), r: 5, fill: lost ? '#d62020' : '#1d2330'}, svg);
    text(svg, 'svg:text', `${a.id}`, {class: 'aircraft-label', x: box.x(a.p[0]) + 7, y: box.y(a.p[2]) - 6});
  }
}

function drawPlot(snap, obs) {
  const svg = document.getElementById('plot');
  clear(svg);
  const legend = document.getElementById('plot-legend');
  clear(legend);
  const W = 600, H = 220, L = 40, B = 20;
  const t = snap.series.t_s;
  if (t.length < 2) { text(svg, 'svg:text', 'errors need truth (a simulated run or a log with TRUTH)', {class: 'axis-label', x: 10, y: 20}); return; }
  const lines = [{name: 'formation RMS', values: snap.series.formation_error_m, colour: '#444', width: 2}];
  for (const [id, values] of Object.entries(snap.series.rel_error_m)) {
    const mine = obs && Number(id) === obs.id;
    lines.push({name: `observer ${id} mean`, values, colour: OBSERVER_COLOURS[id % OBSERVER_COLOURS.length],
                width: mine ? 2.5 : 1, opacity: mine ? 1 : 0.35});
  }
  let yMax = 0.1;
  for (const l of lines) for (const v of l.values) if (v !== null && v > yMax) yMax = v;
  yMax = Math.min(yMax * 1.1, 1000);
  const t0 = t[0], t1 = t[t.length - 1];
  const px = v => L + (v - t0) / Math.max(t1 - t0, 1e-3) * (W - L - 6);
  const py = v => H - B - v / yMax * (H - B - 8);
  for (const f of [0, 0.5, 1]) {
    el('svg:line', {class: 'axis', x1: L, x2: W, y1: py(f * yMax), y2: py(f * yMax)}, svg);
    text(svg, 'svg:text', `${fmt(f * yMax, 2)} m`, {class: 'axis-label', x: 2, y: py(f * yMax) + 3});
  }
  text(svg, 'svg:text', `${fmt(t0, 1)} s`, {class: 'axis-label', x: L, y: H - 4});
  text(svg, 'svg:text', `${fmt(t1, 1)} s`, {class: 'axis-label', x: W - 50, y: H - 4});
  for (const l of lines) {
    let d = '', pen = false;
    l.values.forEach((v, k) => {
      if (v === null) { pen = false; return; }
      d += `${pen ? 'L' : 'M'}${px(t[k]).toFixed(1)},${py(v).toFixed(1)} `;
      pen = true;
    });
    if (d) el('svg:path', {d, fill: 'none', stroke: l.colour, 'stroke-width': l.width, 'stroke-opacity': l.opacity || 1}, svg);
    const item = el('span', {}, legend);
    el('i', {class: 'dot'}, item).style.background = l.colour;  // CSSOM: the CSP allows no style attributes
    item.appendChild(document.createTextNode(l.name));
  }
}

function fillTable(id, rows) {
  const body = document.querySelector(`#${id} tbody`);
  clear(body);
  for (const r of rows) {
    const tr = el('tr', r.attrs || {}, body);
    for (const c of r.cells) {
      const td = text(tr, 'td', c === null || c === undefined ? '–' : String(c));
      if (typeof c === 'string' && isNaN(Number(c))) td.className = 'text';
    }
  }
}

function drawTables(snap, obs) {
  const staleFor = new Map();
  for (const o of snap.observers) for (const e of o.estimates) if (e.stale) staleFor.set(e.target, (staleFor.get(e.target) || 0) + 1);
  fillTable('aircraft', snap.aircraft.map(a => ({
    attrs: {class: a.lost.length ? 'lost' : a.stale_by ? 'stale' : '', 'data-id': a.id},
    cells: [`${a.id}${a.id === snap.leader_id ? ' leader' : ''}`, fmt(a.p[0]), fmt(a.p[1]), fmt(a.p[2]),
            fmt(a.formation_error_m), a.stale_by ? `${a.stale_by} observers` : '', a.lost.length ? a.lost.join(', ') : 'ok'],
  })));
  document.getElementById('observer-id').textContent = obs ? obs.id : '–';
  document.getElementById('observer-sub').textContent = obs ? obs.id : '–';
  fillTable('estimates', obs ? obs.estimates.map(e => ({
    attrs: {class: !e.valid ? 'silent' : e.stale ? 'stale' : '', 'data-target': e.target},
    cells: [`${e.target}${e.primary ? ' ◆' : ''}`, e.valid ? (e.stale ? 'stale' : 'yes') : 'no',
            `${SOURCE_NAMES[e.source] || e.source} ${sourcesText(e.sources)}`, fmt(e.p_L[0]), fmt(e.p_L[1]),
            fmt(e.p_L[2]), e.ellipse_L ? fmt(e.ellipse_L.a) : '–', fmt(e.error_m, 3),
            e.yaw_error === null ? '–' : fmt(e.yaw_error * 180 / Math.PI, 1), fmt(e.age_s)],
  })) : []);
  fillTable('health', snap.health.map(h => ({
    attrs: {class: h.lost ? 'lost' : h.silent ? 'silent' : h.state === 'degraded' ? 'stale' : ''},
    cells: [h.channel, h.process, h.lost ? `${h.state}: ${h.lost}` : (h.silent ? 'silent' : h.state), fmt(h.rx_hz, 1),
            fmt(h.tx_hz, 1), h.dropped, h.decode_errors, h.rejected, fmt(h.age_s, 1), h.detail],
  })));
  fillTable('rates', snap.rates.map(r => ({
    attrs: {class: r.nominal_hz > 0 && r.hz < 0.5 * r.nominal_hz ? 'stale' : ''},
    cells: [r.channel, fmt(r.hz, 1), r.nominal_hz > 0 ? fmt(r.nominal_hz, 0) : ''],
  })));
}

function updateObserverSelect(snap, obs) {
  const select = document.getElementById('observer');
  const ids = snap.observers.map(o => String(o.id));
  const have = Array.from(select.options).map(o => o.value);
  if (ids.join(',') !== have.join(',')) {
    clear(select);
    for (const id of ids) text(select, 'option', `aircraft ${id}`, {value: id});
  }
  if (obs) select.value = String(obs.id);
}

function drawReplay(snap) {
  const box = document.getElementById('replay');
  box.hidden = snap.mode !== 'replay';
  document.getElementById('mode').textContent = snap.mode === 'replay' ? 'replay' : 'live';
  if (snap.mode !== 'replay') return;
  const r = snap.replay;
  document.getElementById('play').textContent = r.playing ? 'pause' : 'play';
  document.getElementById('position').textContent = fmt(r.position_s, 1);
  document.getElementById('duration').textContent = fmt(r.duration_s, 1);
  const seek = document.getElementById('seek');
  seek.max = r.duration_s;
  if (document.activeElement !== seek) seek.value = r.position_s;
}

// What the page keeps between updates: trails per aircraft, the series' points, heartbeat rows.
let kept = null;
function keepLast(list, n) { if (list.length > n) list.splice(0, list.length - n); }
function seriesPoints(series) {
  return series.t_s.map((t, k) => {
    const rel = {};
    for (const [id, column] of Object.entries(series.rel_error_m)) if (column[k] !== null) rel[id] = column[k];
    return {t, formation: series.formation_error_m[k], rel};
  });
}
function merge(msg) {
  if (msg.full !== false) {
    kept = {epoch: msg.epoch, trails: new Map(), points: msg.series ? seriesPoints(msg.series) : [], health: new Map()};
    for (const a of msg.aircraft) kept.trails.set(a.id, a.trail || []);
    for (const h of msg.health || []) kept.health.set(h.channel, h);
    return msg;  // already whole
  }
  if (!kept || kept.epoch !== msg.epoch) return null;  // an update for another run: wait for the next whole one
  for (const a of msg.aircraft) {
    const trail = kept.trails.get(a.id) || [];
    trail.push(...a.trail_new);
    keepLast(trail, msg.trail_points);
    kept.trails.set(a.id, trail);
    a.trail = trail;
  }
  kept.points.push(...seriesPoints(msg.series_new));
  keepLast(kept.points, msg.series_points);
  for (const h of msg.health_changed) kept.health.set(h.channel, h);
  // The series as the server writes it: a column per observer present in the points kept.
  const ids = new Set();
  for (const p of kept.points) for (const id of Object.keys(p.rel)) ids.add(id);
  const rel = {};
  for (const id of ids) rel[id] = kept.points.map(p => (id in p.rel ? p.rel[id] : null));
  msg.series = {t_s: kept.points.map(p => p.t), formation_error_m: kept.points.map(p => p.formation), rel_error_m: rel};
  // The rows by channel, aged from the newest heartbeat as the server does.
  const channels = Array.from(kept.health.keys()).sort((x, y) => (x < y ? -1 : x > y ? 1 : 0));
  msg.health = channels.map(c => {
    const h = kept.health.get(c);
    const ageS = Math.max(0, msg.health_newest_wall_utime - h.wall_utime) * 1e-6;
    return Object.assign({}, h, {age_s: ageS, silent: ageS > msg.heartbeat_silent_s});
  });
  return msg;
}

function receive(msg) {
  const snap = merge(msg);
  if (snap) render(snap);
}

function render(snap) {
  latest = snap;
  lastUpdateMs = performance.now();
  const obs = chosen(snap);
  follow(obs);
  const t = document.getElementById('msg-time');
  t.textContent = snap.now_utime >= 0 ? fmt(snap.now_utime / 1e6, 3) : '–';
  t.dataset.utime = snap.now_utime;
  // For the tests and the curious: when (wall clock, ms) each message time reached the page.
  latencyLog.push(`${snap.now_utime} ${(performance.timeOrigin + performance.now()).toFixed(1)}`);
  if (latencyLog.length > 200) latencyLog.shift();
  document.getElementById('latency-log').textContent = latencyLog.join('\n');
  document.getElementById('formation-error').textContent = fmt(snap.formation_error_m, 3);
  updateObserverSelect(snap, obs);
  drawMap(snap, obs);
  drawSide(snap, obs);
  drawPlot(snap, obs);
  drawTables(snap, obs);
  drawReplay(snap);
  const c = document.getElementById('connection');
  c.textContent = 'receiving';
  c.className = 'badge ok';
}

// A stream that stops delivering is shown at once: the page must never look live when it is not.
setInterval(() => {
  if (performance.now() - lastUpdateMs > 1000) {
    const c = document.getElementById('connection');
    c.textContent = latest ? 'no update for ' + ((performance.now() - lastUpdateMs) / 1000).toFixed(0) + ' s' : 'no data';
    c.className = 'badge bad';
  }
}, 500);

// The stream carries only the drawn observer's estimates (?observer=N: a twentieth of the text for
// twenty aircraft); it is opened again when the drawn observer changes. null: every observer's.
let streamObserver = null, source = null;
function connect(observer) {
  streamObserver = observer;
  if (!window.EventSource) return;
  if (source) source.close();
  source = new EventSource(observer === null ? '/events' : `/events?observer=${observer}`);
  source.onmessage = ev => { try { receive(JSON.parse(ev.data)); } catch (e) { console.error(e); } };
  source.onerror = () => { /* EventSource reconnects by itself */ };
}
function follow(obs) {
  const id = obs ? obs.id : null;
  if (id !== streamObserver) connect(id);
}
function poll() {
  const query = streamObserver === null ? '' : `?observer=${streamObserver}`;
  fetch('/state' + query, {cache: 'no-store'}).then(r => r.json()).then(receive).catch(() => {}).finally(() => setTimeout(poll, 200));
}

function control(query) {
  fetch('/control?' + query, {method: 'POST', headers: {'X-Glint-View': '1'}}).catch(() => {});
}

document.getElementById('observer').addEventListener('change', ev => {
  chosenObserver = Number(ev.target.value);
  const url = new URL(window.location.href);
  url.searchParams.set('observer', String(chosenObserver));
  window.history.replaceState(null, '', url);
  if (latest) render(latest);
});
document.getElementById('play').addEventListener('click', () => {
  if (latest && latest.replay) control(`play=${latest.replay.playing ? 0 : 1}`);
});
document.getElementById('speed').addEventListener('change', ev => control(`speed=${encodeURIComponent(ev.target.value)}`));
document.getElementById('seek').addEventListener('change', ev => control(`seek=${encodeURIComponent(ev.target.value)}`));

// ?hold=N (headless tests): an image on a delayed /state keeps the page "loading" for N ms, so a
// headless browser dumps its DOM after N ms of live updates, not at the first paint.
if (params.has('hold')) el('img', {src: `/state?delay_ms=${Number(params.get('hold')) | 0}`, alt: '', hidden: ''}, document.body);
connect(chosenObserver);
if (!window.EventSource) poll();
