// The scene view: map, agents, the target's history and ground truth, reference paths and
// candidates drawn on a canvas in world coordinates (metres, y up), with wheel zoom around
// the cursor, drag to pan, click picking of agents and candidates and hover hit-testing.
// Each layer is one Path2D built when the data changes (a few stroke calls per frame, not
// one DOM node per candidate), redrawn as vectors at the device's pixel ratio on every view
// change, so the map stays crisp at any zoom. While the view moves (a drag, the wheel), each
// frame is the last full drawing moved and scaled (one image copy, so 8,000 candidates pan
// as smoothly as 300); REST_MS after the view stops it is drawn in full again. Order, colours, widths and markers come from
// the figures' one style table (figure_style.json), which `prime render` compiles in: the
// page and the PNG/SVG agree; the ground truth is drawn last, with its end marker.
export const FIGURE_STYLE = await (await fetch(new URL('./figure_style.json', import.meta.url))).json();
const STYLE = Object.fromEntries(FIGURE_STYLE.layers.map((l) => [l.name, l]));
const SCORE_MAP = FIGURE_STYLE.score_map;
const GAINED = '#1a7f37', LOST = '#c62828';

// Colour and opacity of t in [0, 1] on the score map (stops interpolated linearly).
export function scoreStyle(t) {
  const stops = SCORE_MAP.stops;
  const x = Math.min(1, Math.max(0, Number.isFinite(t) ? t : 0)) * (stops.length - 1);
  const i = Math.min(Math.floor(x), stops.length - 1), j = Math.min(i + 1, stops.length - 1), f = x - i;
  const rgb = (h) => [1, 3, 5].map((k) => parseInt(h.slice(k, k + 2), 16));
  const a = rgb(stops[i]), b = rgb(stops[j]);
  const c = a.map((v, k) => Math.round(v + f * (b[k] - v)));
  return { colour: `rgb(${c.join(',')})`, opacity: SCORE_MAP.min_opacity + (x / (stops.length - 1)) * (SCORE_MAP.max_opacity - SCORE_MAP.min_opacity) };
}

// Scores on the figures' log scale: the best is 1, `decades` below it 0.
export function scoreFraction(score, best) {
  return best > 0 && score > 0 ? 1 + Math.log10(score / best) / SCORE_MAP.decades : 0;
}

// In drawing order; "optional" layers (scores) start hidden. The scores layer's colour is
// its colour bar, usable as a CSS background.
export const LAYERS = FIGURE_STYLE.layers.map((l) => ({
  name: l.name, label: l.label, optional: !!l.optional,
  colour: l.name === 'scores' ? `linear-gradient(to right, ${SCORE_MAP.stops.join(', ')})` : l.colour,
}));

function polylinePath(path, xs, ys, from = 0, to = xs.length) {
  let pen = false;
  for (let i = from; i < to; ++i) {
    const x = xs[i], y = ys[i];
    if (x === null || y === null || x === undefined || !Number.isFinite(x) || !Number.isFinite(y)) { pen = false; continue; }
    if (pen) path.lineTo(x, y); else { path.moveTo(x, y); pen = true; }
  }
}
function pairsPath(path, pairs, close = false) {
  pairs.forEach(([x, y], i) => (i ? path.lineTo(x, y) : path.moveTo(x, y)));
  if (close && pairs.length) path.closePath();
}
// Candidates go into paths of at most CHUNK polylines: one path of thousands of crossing
// polylines rasterises in time that grows much faster than its size (0.5 fps at 8,000
// candidates in one path, measured), many small ones in time proportional to it.
const CHUNK = 48;
const REST_MS = 150;
class Chunked {
  constructor() { this.paths = []; this.count = 0; }
  current() {
    if (this.count % CHUNK === 0) this.paths.push(new Path2D());
    this.count += 1;
    return this.paths[this.paths.length - 1];
  }
}

// Squared distance from q to the segment a-b.
function segmentDistance2(qx, qy, ax, ay, bx, by) {
  const dx = bx - ax, dy = by - ay;
  const len2 = dx * dx + dy * dy;
  let t = len2 > 0 ? ((qx - ax) * dx + (qy - ay) * dy) / len2 : 0;
  t = Math.max(0, Math.min(1, t));
  const ex = ax + t * dx - qx, ey = ay + t * dy - qy;
  return ex * ex + ey * ey;
}

export class SceneView {
  // handlers: onPickAgent(trackId), onPickCandidate({kind, index}), onHoverCandidate(selection|null, clientX, clientY),
  // onViewChange(view)
  constructor(canvas, handlers) {
    this.canvas = canvas;
    this.ctx = canvas.getContext('2d');
    this.handlers = handlers;
    this.scene = null;
    this.prediction = null;
    this.t0 = 0;
    this.target = null;
    this.visible = new Set(LAYERS.map((l) => l.name));
    this.hiddenReasons = new Set();
    this.view = null;  // {cx, cy, w}: centre and width in metres
    this.selected = null;  // {kind, index}
    this.hovered = null;
    this.delta = null;  // {gained: [candidate], lost: [candidate]} against a pinned set
    this.layers = {};
    this.frames = 0;  // frames drawn, for the benchmark's fps
    this.fullDrawMs = 0;  // the last full (vector) drawing, for the benchmark
    this.version = 0;  // bumped by every change of what is drawn (not of the view)
    this.cache = document.createElement('canvas');  // the last full drawing
    this.cached = null;  // {view, version, width, height} of this.cache
    this.viewMovedAt = -Infinity;
    this.installInteraction();
    new ResizeObserver(() => this.resize()).observe(canvas);
    this.resize();
  }

  resize() {
    const r = this.canvas.getBoundingClientRect();
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(r.width * dpr)), h = Math.max(1, Math.round(r.height * dpr));
    if (this.canvas.width !== w || this.canvas.height !== h) { this.canvas.width = w; this.canvas.height = h; }
    this.requestDraw();
  }

  setScene(scene) {
    this.scene = scene;
    this.prediction = null;
    this.selected = null;
    this.hovered = null;
    this.delta = null;
    this.buildMap();
    this.buildPrediction();
    this.requestDraw();
  }

  setSample(target, t0) {
    this.target = target;
    this.t0 = t0;
    this.requestDraw();
  }

  setPrediction(prediction) {
    this.prediction = prediction;
    this.hovered = null;
    this.buildPrediction();
    this.requestDraw();
  }

  setDelta(delta) {
    this.delta = delta;
    this.layers.gained = null;
    this.layers.lost = null;
    if (delta) {
      for (const [key, list] of [['gained', delta.gained], ['lost', delta.lost]]) {
        const path = new Chunked();
        for (const c of list) if (c.states) polylinePath(path.current(), c.states.x, c.states.y);
        this.layers[key] = path;
      }
    }
    this.requestDraw();
  }

  // Other methods' forecasts on this sample (POST /api/forecast): [{name, colour,
  // trajectories: [{x, y, probability}]}], each trajectory a line as wide as its probability
  // makes it, with its end marker; null: none.
  setMethods(methods) {
    this.methods = (methods || []).map((m) => ({
      name: m.name, colour: m.colour,
      lines: (m.trajectories || []).map((t) => {
        const path = new Path2D();
        polylinePath(path, t.x, t.y);
        const n = t.x.length - 1;
        return { path, width: 1.2 + 3 * (t.probability || 0), end: n >= 0 ? [t.x[n], t.y[n]] : null };
      }),
    }));
    this.requestDraw();
  }

  setLayers(visible, hiddenReasons) {
    this.visible = new Set(visible);
    this.hiddenReasons = new Set(hiddenReasons);
    this.requestDraw();
  }

  select(selection) {
    this.selected = selection;
    this.requestDraw();
  }

  candidate(selection) {
    if (!selection || !this.prediction) return null;
    const list = selection.kind === 'feasible' ? this.prediction.feasible_candidates : this.prediction.rejected_candidates;
    return list[selection.index] || null;
  }

  // The step index of the raw recording shown at grid step t (samples live on the 10 Hz grid).
  rawIndex(t) {
    if (!this.scene) return t;
    const gridDt = this.scene.sampling ? this.scene.sampling.dt : this.scene.dt;
    return Math.min(this.scene.num_steps - 1, Math.max(0, Math.round((t * gridDt) / this.scene.dt)));
  }

  // Fits the target's surroundings (its history, the candidates) or the whole map.
  fit() {
    const box = { x0: Infinity, y0: Infinity, x1: -Infinity, y1: -Infinity };
    const add = (x, y) => {
      if (x === null || y === null || !Number.isFinite(x) || !Number.isFinite(y)) return;
      box.x0 = Math.min(box.x0, x); box.y0 = Math.min(box.y0, y);
      box.x1 = Math.max(box.x1, x); box.y1 = Math.max(box.y1, y);
    };
    const p = this.prediction;
    if (p && p.feasible_candidates.length && p.feasible_candidates[0].states) {
      for (const c of p.feasible_candidates) add(c.states.x[c.states.x.length - 1], c.states.y[c.states.y.length - 1]);
    }
    const track = this.track(this.target);
    const now = this.rawIndex(this.t0);
    if (track) for (let i = Math.max(0, this.rawIndex(this.t0 - 30)); i <= now; ++i) add(track.x[i], track.y[i]);
    if (!Number.isFinite(box.x0) && this.scene && this.scene.bounds) {
      const [x0, y0, x1, y1] = this.scene.bounds;
      add(x0, y0); add(x1, y1);
    }
    if (!Number.isFinite(box.x0)) return;
    const margin = 12;
    this.view = { cx: (box.x0 + box.x1) / 2, cy: (box.y0 + box.y1) / 2, w: Math.max(50, box.x1 - box.x0 + 2 * margin, (box.y1 - box.y0 + 2 * margin) * this.aspect()) };
    this.requestDraw();
  }

  aspect() {
    const r = this.canvas.getBoundingClientRect();
    return r.height > 0 ? r.width / r.height : 1.5;
  }

  // Canvas size in CSS pixels (what a download of the view should be).
  size() {
    const r = this.canvas.getBoundingClientRect();
    return { width: Math.max(1, Math.round(r.width)), height: Math.max(1, Math.round(r.height)) };
  }

  setView(view) {
    this.view = view;
    this.requestDraw(true);
  }

  track(id) {
    return this.scene ? this.scene.tracks.find((t) => t.id === id) : null;
  }

  // ---------- building the layers' paths (when the data changes) ----------
  buildMap() {
    const L = this.layers;
    L.drivable = new Path2D();
    L.laneFill = new Path2D();
    L.laneEdges = new Path2D();
    L.centerlines = new Path2D();
    if (!this.scene) return;
    for (const area of this.scene.map.drivable_areas) pairsPath(L.drivable, area.boundary, true);
    for (const lane of this.scene.map.lanes) {
      if (!this.scene.map.drivable_areas.length) pairsPath(L.laneFill, lane.left.concat([...lane.right].reverse()), true);
      pairsPath(L.laneEdges, lane.left);
      pairsPath(L.laneEdges, lane.right);
      pairsPath(L.centerlines, lane.centerline);
    }
  }

  buildPrediction() {
    const L = this.layers;
    L.reachable = new Path2D();
    L.unreachable = new Path2D();
    L.rejected = new Map();
    L.feasible = new Chunked();
    L.scores = [];
    L.selected = new Path2D();
    L.selectedEnds = [];
    L.gt = null;
    const p = this.prediction;
    if (!p) return;
    for (const path of p.paths) pairsPath(path.reachable ? L.reachable : L.unreachable, path.centerline);
    for (const c of p.rejected_candidates) {
      if (!c.states) continue;
      if (!L.rejected.has(c.reason)) L.rejected.set(c.reason, new Chunked());
      polylinePath(L.rejected.get(c.reason).current(), c.states.x, c.states.y);
    }
    for (const c of p.feasible_candidates) if (c.states) polylinePath(L.feasible.current(), c.states.x, c.states.y);
    // Scores bucketed by their colour on the log scale (one stroke per bucket), best on top.
    const scores = p.prediction && p.prediction.scores;
    if (scores && scores.length === p.feasible_candidates.length) {
      const best = Math.max(0, ...scores.filter(Number.isFinite));
      const buckets = new Map();
      scores.forEach((s, i) => {
        const c = p.feasible_candidates[i];
        if (!c.states) return;
        const b = Math.round(Math.min(1, Math.max(0, scoreFraction(s, best))) * 20);
        if (!buckets.has(b)) buckets.set(b, new Chunked());
        polylinePath(buckets.get(b).current(), c.states.x, c.states.y);
      });
      L.scores = [...buckets.entries()].sort((a, b) => a[0] - b[0]).map(([b, path]) => ({ path, ...scoreStyle(b / 20) }));
    }
    if (p.prediction) {
      for (const t of p.prediction.trajectories) {
        polylinePath(L.selected, t.x, t.y);
        const n = t.x.length - 1;
        if (n >= 0) L.selectedEnds.push([t.x[n], t.y[n]]);
      }
    }
    if (p.ground_truth) {
      const xs = p.ground_truth.x, ys = p.ground_truth.y;
      const line = new Path2D();
      polylinePath(line, xs, ys);
      let n = xs.length - 1;
      while (n >= 0 && (xs[n] === null || ys[n] === null)) --n;
      L.gt = { line, end: n >= 0 ? [xs[n], ys[n]] : null };
    }
  }

  // ---------- drawing (every frame) ----------
  // viewOnly: only the view moved (drawn from the cache while it keeps moving).
  requestDraw(viewOnly = false) {
    if (viewOnly) this.viewMovedAt = performance.now(); else this.version += 1;
    if (this.drawPending) return;
    this.drawPending = true;
    requestAnimationFrame(() => { this.drawPending = false; this.draw(); });
  }

  // World -> CSS pixels.
  screenOf(x, y) {
    const r = this.canvas.getBoundingClientRect();
    const k = r.width / this.view.w;
    return { x: r.width / 2 + (x - this.view.cx) * k, y: r.height / 2 - (y - this.view.cy) * k };
  }

  draw() {
    const moving = performance.now() - this.viewMovedAt < REST_MS;
    const c = this.cached;
    if (moving && c && c.version === this.version && c.width === this.canvas.width && c.height === this.canvas.height && this.view) {
      this.drawMoved();
      clearTimeout(this.restTimer);
      this.restTimer = setTimeout(() => { this.viewMovedAt = -Infinity; this.requestDraw(); }, REST_MS);
      return;
    }
    const start = performance.now();
    this.drawFull();
    this.fullDrawMs = performance.now() - start;
    if (this.view && this.scene) {
      this.cache.width = this.canvas.width;
      this.cache.height = this.canvas.height;
      this.cache.getContext('2d').drawImage(this.canvas, 0, 0);
      this.cached = { view: { ...this.view }, version: this.version, width: this.canvas.width, height: this.canvas.height };
    }
  }

  // The cached full drawing, moved and scaled from its view to the current one.
  drawMoved() {
    const ctx = this.ctx;
    const r = this.canvas.getBoundingClientRect();
    const dpr = this.canvas.width / Math.max(1, r.width);
    const v0 = this.cached.view, v = this.view;
    const k1 = r.width / v.w, a = v0.w / v.w;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.globalAlpha = 1;
    ctx.fillStyle = '#fafafa';
    ctx.fillRect(0, 0, this.canvas.width, this.canvas.height);
    ctx.setTransform(a, 0, 0, a, dpr * (r.width / 2 + (v0.cx - v.cx) * k1) - dpr * (r.width / 2) * a,
      dpr * (r.height / 2 - (v0.cy - v.cy) * k1) - dpr * (r.height / 2) * a);
    ctx.drawImage(this.cache, 0, 0);
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    this.frames += 1;
  }

  drawFull() {
    const ctx = this.ctx;
    const dpr = this.canvas.width / Math.max(1, this.canvas.getBoundingClientRect().width || 1);
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.clearRect(0, 0, this.canvas.width, this.canvas.height);
    ctx.fillStyle = '#fafafa';
    ctx.fillRect(0, 0, this.canvas.width, this.canvas.height);
    this.frames += 1;
    if (!this.scene || !this.view) return;
    const r = this.canvas.getBoundingClientRect();
    const k = r.width / this.view.w;  // CSS px per metre
    const world = () => ctx.setTransform(dpr * k, 0, 0, -dpr * k, dpr * (r.width / 2 - this.view.cx * k), dpr * (r.height / 2 + this.view.cy * k));
    const px = 1 / k;  // one CSS pixel in metres
    const stroke = (path, colour, widthPx, opacity = 1, dash = null) => {
      ctx.globalAlpha = opacity;
      ctx.strokeStyle = colour;
      ctx.lineWidth = widthPx * px;
      ctx.setLineDash(dash ? dash.map((d) => d * px) : []);
      if (path instanceof Chunked) for (const part of path.paths) ctx.stroke(part);
      else ctx.stroke(path);
    };
    const fill = (path, colour, opacity = 1) => { ctx.globalAlpha = opacity; ctx.fillStyle = colour; ctx.fill(path); };
    // A marker of constant pixel size at world (x, y).
    const marker = (x, y, colour, sizePx, shape) => {
      const s = this.screenOf(x, y);
      ctx.save();
      ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
      ctx.globalAlpha = 1;
      ctx.fillStyle = colour;
      ctx.beginPath();
      if (shape === 'square') ctx.rect(s.x - sizePx / 2, s.y - sizePx / 2, sizePx, sizePx);
      else ctx.arc(s.x, s.y, sizePx / 2, 0, 2 * Math.PI);
      ctx.fill();
      ctx.restore();
    };
    const S = STYLE, L = this.layers, on = (name) => this.visible.has(name);
    ctx.lineJoin = 'round';
    ctx.lineCap = 'round';
    world();
    if (on('drivable')) { fill(L.drivable, S.drivable.colour); fill(L.laneFill, S.map.fill || S.map.colour); }
    if (on('map')) {
      stroke(L.laneEdges, S.map.colour, S.map.width);
      stroke(L.centerlines, '#c9ced4', 1, 1, [3, 4]);
    }
    const p = this.prediction;
    const now = this.rawIndex(this.t0);
    if (on('agents')) this.drawAgents(ctx, now, false, px);
    if (p) {
      if (on('paths')) {
        stroke(L.reachable, S.paths.colour, S.paths.width, S.paths.opacity, S.paths.dash || [6, 4]);
        stroke(L.unreachable, '#bbb', S.paths.width, S.paths.opacity, S.paths.dash || [6, 4]);
      }
      if (on('rejected')) {
        const colours = new Map((p.reasons || []).map((x) => [x.name, x.colour]));
        for (const [reason, path] of L.rejected) {
          if (!this.hiddenReasons.has(reason)) stroke(path, colours.get(reason) || S.rejected.colour, S.rejected.width, S.rejected.opacity);
        }
      }
      if (on('candidates')) stroke(L.feasible, S.candidates.colour, S.candidates.width, S.candidates.opacity);
      if (on('scores')) for (const b of L.scores) stroke(b.path, b.colour, S.scores.width, b.opacity);
      if (this.delta) {
        if (L.lost) stroke(L.lost, LOST, 1.6, 0.9, [4, 3]);
        if (L.gained) stroke(L.gained, GAINED, 1.6, 0.9);
      }
    }
    if (on('history')) this.drawAgents(ctx, now, true, px);
    if (p && on('selected')) {
      stroke(L.selected, S.selected.colour, S.selected.width, S.selected.opacity);
      for (const [x, y] of L.selectedEnds) marker(x, y, S.selected.colour, S.selected.marker_px, 'round');
    }
    for (const [sel, colour, width] of [[this.hovered, '#555', 2.5], [this.selected, '#000', 3]]) {
      const c = this.candidate(sel);
      if (!c || !c.states) continue;
      const path = new Path2D();
      polylinePath(path, c.states.x, c.states.y);
      stroke(path, colour, width);
      if (!c.feasible && c.reject_step >= 0) marker(c.states.x[c.reject_step], c.states.y[c.reject_step], '#ff8f00', 9, 'round');
    }
    for (const m of this.methods || []) {
      for (const line of m.lines) {
        stroke(line.path, m.colour, line.width, 0.9, [5, 3]);
        if (line.end) marker(line.end[0], line.end[1], m.colour, 6, 'square');
      }
    }
    // The truth last: above candidates, selected modes and the highlight.
    if (p && L.gt && on('gt')) {
      stroke(L.gt.line, S.gt.colour, S.gt.width, S.gt.opacity);
      if (L.gt.end) {
        marker(L.gt.end[0], L.gt.end[1], S.gt.marker_outline || FIGURE_STYLE.outline, S.gt.marker_px + 3, 'square');
        marker(L.gt.end[0], L.gt.end[1], S.gt.colour, S.gt.marker_px, 'square');
      }
    }
    ctx.globalAlpha = 1;
    ctx.setLineDash([]);
  }

  // Other agents (target=false) or the target with its history (target=true), at raw step `now`.
  drawAgents(ctx, now, target, px) {
    const S = STYLE;
    const p = this.prediction;
    for (const track of this.scene.tracks) {
      const isTarget = track.id === this.target;
      if (isTarget !== target || !track.valid[now]) continue;
      ctx.globalAlpha = 1;
      ctx.setLineDash([]);
      const line = new Path2D();
      if (isTarget) {
        const steps = p && p.sample ? p.sample.history_steps : 20;
        polylinePath(line, track.x, track.y, this.rawIndex(this.t0 - steps + 1), now + 1);
        ctx.strokeStyle = S.history.colour;
        ctx.lineWidth = S.history.width * px;
      } else {
        polylinePath(line, track.x, track.y, this.rawIndex(this.t0 - 20), now + 1);
        ctx.globalAlpha = S.agents.opacity;
        ctx.strokeStyle = S.agents.colour;
        ctx.lineWidth = px;
      }
      ctx.stroke(line);
      const length = track.size ? track.size.length : track.vehicle ? 4.5 : 1;
      const width = track.size ? track.size.width : track.vehicle ? 2 : 1;
      let heading = track.heading[now];
      if (heading === null || heading === undefined) {
        const prev = Math.max(0, now - 1);
        heading = track.valid[prev] ? Math.atan2(track.y[now] - track.y[prev], track.x[now] - track.x[prev]) : 0;
      }
      ctx.save();
      ctx.translate(track.x[now], track.y[now]);
      ctx.rotate(heading);
      ctx.globalAlpha = isTarget ? S.history.fill_opacity : S.agents.fill_opacity;
      ctx.fillStyle = isTarget ? S.history.colour : track.vehicle ? S.agents.colour : '#9db7cc';
      ctx.fillRect(-length / 2, -width / 2, length, width);
      ctx.globalAlpha = 1;
      ctx.strokeStyle = FIGURE_STYLE.outline;
      ctx.lineWidth = px;
      ctx.strokeRect(-length / 2, -width / 2, length, width);
      ctx.restore();
    }
  }

  // ---------- interaction ----------
  toWorld(clientX, clientY) {
    const r = this.canvas.getBoundingClientRect();
    const w = this.view.w, h = w / this.aspect();
    return { x: this.view.cx - w / 2 + ((clientX - r.left) / r.width) * w, y: this.view.cy + h / 2 - ((clientY - r.top) / r.height) * h };
  }

  metresPerPixel() {
    return this.view.w / Math.max(1, this.canvas.getBoundingClientRect().width);
  }

  pick(clientX, clientY) {
    if (!this.scene || !this.view) return;
    const q = this.toWorld(clientX, clientY);
    const tolerance = 8 * this.metresPerPixel();
    if (this.visible.has('agents')) {
      const now = this.rawIndex(this.t0);
      let best = null, bestD = Infinity;
      for (const t of this.scene.tracks) {
        if (!t.valid[now] || !t.vehicle) continue;
        const d = Math.hypot(t.x[now] - q.x, t.y[now] - q.y);
        const reach = Math.max(tolerance, t.size ? t.size.length / 2 : 2.5);
        if (d < reach && d < bestD) { best = t; bestD = d; }
      }
      if (best) { this.handlers.onPickAgent(best.id); return; }
    }
    const best = this.candidateAt(q, tolerance);
    if (best) this.handlers.onPickCandidate(best);
  }

  // The visible candidate passing nearest to q (within tolerance metres), or null: the
  // distance to each drawn segment, feasible ones first on a tie.
  candidateAt(q, tolerance) {
    const p = this.prediction;
    if (!p) return null;
    let best = null, bestD = tolerance * tolerance;
    const scan = (list, kind) => {
      for (let index = 0; index < list.length; ++index) {
        const c = list[index];
        if (!c.states) continue;
        if (kind === 'rejected' && this.hiddenReasons.has(c.reason)) continue;
        const xs = c.states.x, ys = c.states.y;
        for (let i = 1; i < xs.length; ++i) {
          const d = segmentDistance2(q.x, q.y, xs[i - 1], ys[i - 1], xs[i], ys[i]);
          if (d < bestD) { bestD = d; best = { kind, index }; }
        }
      }
    };
    if (this.visible.has('candidates') || this.visible.has('scores')) scan(p.feasible_candidates, 'feasible');
    if (this.visible.has('rejected')) scan(p.rejected_candidates, 'rejected');
    return best;
  }

  // Hovering highlights the candidate under the cursor and reports it; one scan per frame.
  hover(clientX, clientY) {
    if (this.hoverPending || !this.scene || !this.view) return;
    this.hoverPending = true;
    requestAnimationFrame(() => {
      this.hoverPending = false;
      if (!this.view) return;
      const best = this.candidateAt(this.toWorld(clientX, clientY), 6 * this.metresPerPixel());
      const key = best ? best.kind + ':' + best.index : '';
      if (key !== this.hoveredKey) { this.hovered = best; this.requestDraw(); }
      this.hoveredKey = key;
      if (this.handlers.onHoverCandidate) this.handlers.onHoverCandidate(best, clientX, clientY);
    });
  }

  installInteraction() {
    let drag = null;
    const c = this.canvas;
    c.addEventListener('pointerdown', (e) => {
      if (!this.view) return;
      drag = { x: e.clientX, y: e.clientY, view: { ...this.view }, moved: false };
      c.setPointerCapture(e.pointerId);
    });
    c.addEventListener('pointermove', (e) => {
      if (!drag) { this.hover(e.clientX, e.clientY); return; }
      const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
      if (Math.abs(dx) + Math.abs(dy) > 3) { drag.moved = true; c.classList.add('dragging'); }
      if (!drag.moved) return;
      const mpp = this.metresPerPixel();
      this.view = { cx: drag.view.cx - dx * mpp, cy: drag.view.cy + dy * mpp, w: drag.view.w };
      this.requestDraw(true);
    });
    c.addEventListener('pointerup', (e) => {
      if (!drag) return;
      const wasDrag = drag.moved;
      drag = null;
      c.classList.remove('dragging');
      if (wasDrag) this.handlers.onViewChange(this.view);
      else this.pick(e.clientX, e.clientY);
    });
    c.addEventListener('pointerleave', () => {
      if (this.hovered) { this.hovered = null; this.hoveredKey = ''; this.requestDraw(); }
      if (this.handlers.onHoverCandidate) this.handlers.onHoverCandidate(null, 0, 0);
    });
    c.addEventListener('wheel', (e) => {
      if (!this.view) return;
      e.preventDefault();
      const anchor = this.toWorld(e.clientX, e.clientY);
      const factor = Math.exp(Math.sign(e.deltaY) * 0.15);
      const w = Math.min(5000, Math.max(5, this.view.w * factor));
      const k = w / this.view.w;
      this.view = { cx: anchor.x + (this.view.cx - anchor.x) * k, cy: anchor.y + (this.view.cy - anchor.y) * k, w };
      this.requestDraw(true);
      this.handlers.onViewChange(this.view);
    }, { passive: false });
  }
}
