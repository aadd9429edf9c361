// The scene view: map, agents, the target's history and ground truth, reference paths and
// candidates drawn into an inline SVG in world coordinates (metres, y up), with wheel zoom
// around the cursor, drag to pan, click picking of agents and candidates, hover to inspect.
// Order, colours, widths and markers come from the figures' one style table
// (figure_style.json), which `prime render` compiles in: the page and the PNG/SVG agree.
const NS = 'http://www.w3.org/2000/svg';

export const FIGURE_STYLE = await (await fetch(new URL('./figure_style.json', import.meta.url))).json();
const STYLE = Object.fromEntries(FIGURE_STYLE.layers.map((l) => [l.name, l]));
const SCORE_MAP = FIGURE_STYLE.score_map;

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

function el(name, attrs = {}, parent = null) {
  const node = document.createElementNS(NS, name);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  if (parent) parent.appendChild(node);
  return node;
}

const fmt = (v) => (Math.round(v * 100) / 100).toString();
const pointsOf = (pairs) => pairs.map(([x, y]) => `${fmt(x)},${fmt(y)}`).join(' ');
const columnPoints = (xs, ys, from = 0, to = xs.length) => {
  const out = [];
  for (let i = from; i < to; ++i) if (xs[i] !== null && ys[i] !== null) out.push(`${fmt(xs[i])},${fmt(ys[i])}`);
  return out.join(' ');
};

export class SceneView {
  // handlers: onPickAgent(trackId), onPickCandidate({kind, index}), onViewChange(view)
  constructor(svg, handlers) {
    this.svg = svg;
    this.handlers = handlers;
    this.scene = null;
    this.prediction = null;
    this.t0 = 0;
    this.target = null;
    this.visible = new Set(LAYERS.map((l) => l.name));
    this.hiddenReasons = new Set();
    this.view = null;  // {cx, cy, w}: centre and width in metres
    this.selected = null;  // {kind, index}
    this.world = el('g', { transform: 'scale(1,-1)' }, svg);
    this.installInteraction();
    new ResizeObserver(() => this.applyView()).observe(svg);
  }

  setScene(scene) {
    this.scene = scene;
    this.prediction = null;
    this.selected = null;
    this.redraw();
  }

  setSample(target, t0) {
    this.target = target;
    this.t0 = t0;
  }

  setPrediction(prediction) {
    this.prediction = prediction;
    this.redraw();
  }

  setLayers(visible, hiddenReasons) {
    this.visible = new Set(visible);
    this.hiddenReasons = new Set(hiddenReasons);
    for (const g of this.world.querySelectorAll('[data-layer]')) {
      const layer = g.dataset.layer;
      const reason = g.dataset.reason;
      g.style.display = this.visible.has(layer) && !(reason && this.hiddenReasons.has(reason)) ? '' : 'none';
    }
  }

  select(selection) {
    this.selected = selection;
    const old = this.world.querySelector('[data-layer=highlight]');
    if (old) old.remove();
    const c = this.candidate(selection);
    if (!c || !c.states) return;
    const g = el('g', { 'data-layer': 'highlight' }, this.world);
    el('polyline', { points: columnPoints(c.states.x, c.states.y), fill: 'none', stroke: '#000', 'stroke-width': 3,
                     'vector-effect': 'non-scaling-stroke' }, g);
    if (!c.feasible && c.reject_step >= 0) {
      el('circle', { cx: c.states.x[c.reject_step], cy: c.states.y[c.reject_step], r: 0.8, fill: '#ff8f00', stroke: '#000',
                     'vector-effect': 'non-scaling-stroke' }, g);
    }
  }

  candidate(selection) {
    if (!selection || !this.prediction) return null;
    const list = selection.kind === 'feasible' ? this.prediction.feasible_candidates : this.prediction.rejected_candidates;
    return list[selection.index] || null;
  }

  // Fits the target's surroundings (its history, the candidates) or the whole map.
  fit() {
    const box = { x0: Infinity, y0: Infinity, x1: -Infinity, y1: -Infinity };
    const add = (x, y) => {
      if (x === null || y === null) return;
      box.x0 = Math.min(box.x0, x); box.y0 = Math.min(box.y0, y);
      box.x1 = Math.max(box.x1, x); box.y1 = Math.max(box.y1, y);
    };
    const p = this.prediction;
    if (p && p.feasible_candidates.length && p.feasible_candidates[0].states) {
      for (const c of p.feasible_candidates) add(c.states.x[c.states.x.length - 1], c.states.y[c.states.y.length - 1]);
    }
    const track = this.track(this.target);
    if (track) for (let i = Math.max(0, this.t0 - 30); i <= this.t0; ++i) add(track.x[i], track.y[i]);
    if (!Number.isFinite(box.x0) && this.scene && this.scene.bounds) {
      const [x0, y0, x1, y1] = this.scene.bounds;
      add(x0, y0); add(x1, y1);
    }
    if (!Number.isFinite(box.x0)) return;
    const margin = 12;
    this.view = { cx: (box.x0 + box.x1) / 2, cy: (box.y0 + box.y1) / 2, w: Math.max(50, box.x1 - box.x0 + 2 * margin, (box.y1 - box.y0 + 2 * margin) * this.aspect()) };
    this.applyView();
  }

  aspect() {
    const r = this.svg.getBoundingClientRect();
    return r.height > 0 ? r.width / r.height : 1.5;
  }

  setView(view) {
    this.view = view;
    this.applyView();
  }

  applyView() {
    if (!this.view) return;
    const w = this.view.w, h = w / this.aspect();
    // scale(1,-1) maps world y to -y: the box's top edge is -(cy + h/2).
    this.svg.setAttribute('viewBox', `${this.view.cx - w / 2} ${-(this.view.cy + h / 2)} ${w} ${h}`);
  }

  track(id) {
    return this.scene ? this.scene.tracks.find((t) => t.id === id) : null;
  }

  redraw() {
    this.world.replaceChildren();
    if (!this.scene) return;
    // One group per layer, created in the style table's order so that later layers draw
    // on top (the truth last); rejected candidates get a group per reason inside theirs.
    const groups = Object.fromEntries(FIGURE_STYLE.layers.map((l) => [l.name, el('g', { 'data-layer': l.name }, this.world)]));
    const layer = (name, extra = {}) => (Object.keys(extra).length ? el('g', { 'data-layer': name, ...extra }, groups[name]) : groups[name]);
    const stroke = (colour, width, extra = {}) => ({ fill: 'none', stroke: colour, 'stroke-width': width, 'vector-effect': 'non-scaling-stroke', ...extra });
    // A marker of constant pixel size at (x, y): a zero-length stroke with a square or round cap.
    const marker = (x, y, colour, px, cap, parent, extra = {}) =>
      el('polyline', { points: `${fmt(x)},${fmt(y)} ${fmt(x)},${fmt(y)}`, ...stroke(colour, px, { 'stroke-linecap': cap, ...extra }) }, parent);
    const S = STYLE;

    const drivable = layer('drivable');
    for (const area of this.scene.map.drivable_areas) el('polygon', { points: pointsOf(area.boundary), fill: S.drivable.colour, stroke: 'none' }, drivable);
    const map = layer('map');
    for (const lane of this.scene.map.lanes) {
      if (!this.scene.map.drivable_areas.length) {
        el('polygon', { points: pointsOf(lane.left.concat([...lane.right].reverse())), fill: S.map.fill || S.map.colour, stroke: 'none' }, drivable);
      }
      el('polyline', { points: pointsOf(lane.left), ...stroke(S.map.colour, S.map.width) }, map);
      el('polyline', { points: pointsOf(lane.right), ...stroke(S.map.colour, S.map.width) }, map);
      el('polyline', { points: pointsOf(lane.centerline), ...stroke('#c9ced4', 1, { 'stroke-dasharray': '3 4' }) }, map);
    }

    const p = this.prediction;
    if (p) {
      const paths = layer('paths');
      for (const path of p.paths) {
        el('polyline', { points: pointsOf(path.centerline), ...stroke(path.reachable ? S.paths.colour : '#bbb', S.paths.width, { 'stroke-dasharray': (S.paths.dash || [6, 4]).join(' '), opacity: S.paths.opacity }) }, paths);
      }
      const colours = new Map((p.reasons || []).map((r) => [r.name, r.colour]));
      const byReason = new Map();
      p.rejected_candidates.forEach((c, i) => {
        if (!c.states) return;
        if (!byReason.has(c.reason)) byReason.set(c.reason, layer('rejected', { 'data-reason': c.reason }));
        el('polyline', { points: columnPoints(c.states.x, c.states.y), ...stroke(colours.get(c.reason) || S.rejected.colour, S.rejected.width, { opacity: S.rejected.opacity }), 'data-rejected': i }, byReason.get(c.reason));
      });
      const feasible = layer('candidates');
      p.feasible_candidates.forEach((c, i) => {
        if (!c.states) return;
        el('polyline', { points: columnPoints(c.states.x, c.states.y), ...stroke(S.candidates.colour, S.candidates.width, { opacity: S.candidates.opacity }), 'data-feasible': i }, feasible);
      });
      // The evaluator's score of every feasible candidate, as the figures colour it: best on top.
      const scores = p.prediction && p.prediction.scores;
      if (scores && scores.length === p.feasible_candidates.length) {
        const scored = layer('scores');
        const best = Math.max(0, ...scores.filter(Number.isFinite));
        const order = scores.map((s, i) => i).sort((a, b) => scores[a] - scores[b]);
        for (const i of order) {
          const c = p.feasible_candidates[i];
          if (!c.states) continue;
          const { colour, opacity } = scoreStyle(scoreFraction(scores[i], best));
          el('polyline', { points: columnPoints(c.states.x, c.states.y), ...stroke(colour, S.scores.width, { opacity }), 'data-feasible': i, 'data-score': scores[i] }, scored);
        }
      }
      const selected = layer('selected');
      if (p.prediction) {
        for (const t of p.prediction.trajectories) {
          el('polyline', { points: columnPoints(t.x, t.y), ...stroke(S.selected.colour, S.selected.width) }, selected);
          const n = t.x.length - 1;
          marker(t.x[n], t.y[n], S.selected.colour, S.selected.marker_px, 'round', selected, { 'data-probability': t.probability });
        }
      }
      const gt = layer('gt');
      if (p.ground_truth) {
        el('polyline', { points: columnPoints(p.ground_truth.x, p.ground_truth.y), ...stroke(S.gt.colour, S.gt.width) }, gt);
        const xs = p.ground_truth.x, ys = p.ground_truth.y;
        let n = xs.length - 1;
        while (n >= 0 && (xs[n] === null || ys[n] === null)) --n;
        if (n >= 0) {
          marker(xs[n], ys[n], S.gt.marker_outline || FIGURE_STYLE.outline, S.gt.marker_px + 3, 'square', gt);
          marker(xs[n], ys[n], S.gt.colour, S.gt.marker_px, 'square', gt, { 'data-kind': 'ground-truth-end' });
        }
      }
    }

    const agents = layer('agents');
    const history = layer('history');
    for (const track of this.scene.tracks) {
      const isTarget = track.id === this.target;
      if (!track.valid[this.t0]) continue;
      const from = Math.max(0, this.t0 - 20);
      if (isTarget) {
        const steps = p && p.sample ? p.sample.history_steps : 20;
        el('polyline', { points: columnPoints(track.x, track.y, Math.max(0, this.t0 - steps + 1), this.t0 + 1), ...stroke(S.history.colour, S.history.width) }, history);
      } else {
        el('polyline', { points: columnPoints(track.x, track.y, from, this.t0 + 1), ...stroke(S.agents.colour, 1, { opacity: S.agents.opacity }) }, agents);
      }
      const length = track.size ? track.size.length : track.vehicle ? 4.5 : 1;
      const width = track.size ? track.size.width : track.vehicle ? 2 : 1;
      let heading = track.heading[this.t0];
      if (heading === null || heading === undefined) {
        const prev = Math.max(0, this.t0 - 1);
        heading = track.valid[prev] ? Math.atan2(track.y[this.t0] - track.y[prev], track.x[this.t0] - track.x[prev]) : 0;
      }
      const deg = (heading * 180) / Math.PI;
      el('rect', {
        x: -length / 2, y: -width / 2, width: length, height: width, rx: 0.3,
        transform: `translate(${fmt(track.x[this.t0])} ${fmt(track.y[this.t0])}) rotate(${fmt(deg)})`,
        fill: isTarget ? S.history.colour : track.vehicle ? S.agents.colour : '#9db7cc',
        'fill-opacity': isTarget ? S.history.fill_opacity : S.agents.fill_opacity,
        stroke: FIGURE_STYLE.outline, 'stroke-width': 1, 'vector-effect': 'non-scaling-stroke',
        'data-track': track.id,
      }, isTarget ? history : agents);
    }
    this.setLayers(this.visible, this.hiddenReasons);
    if (this.selected) this.select(this.selected);
  }

  toWorld(clientX, clientY) {
    const r = this.svg.getBoundingClientRect();
    const w = this.view.w, h = w / this.aspect();
    return { x: this.view.cx - w / 2 + ((clientX - r.left) / r.width) * w, y: this.view.cy + h / 2 - ((clientY - r.top) / r.height) * h };
  }

  metresPerPixel() {
    return this.view.w / Math.max(1, this.svg.getBoundingClientRect().width);
  }

  pick(clientX, clientY) {
    if (!this.scene || !this.view) return;
    const q = this.toWorld(clientX, clientY);
    const tolerance = 8 * this.metresPerPixel();
    if (this.visible.has('agents')) {
      let best = null, bestD = Infinity;
      for (const t of this.scene.tracks) {
        if (!t.valid[this.t0] || !t.vehicle) continue;
        const d = Math.hypot(t.x[this.t0] - q.x, t.y[this.t0] - q.y);
        const reach = Math.max(tolerance, t.size ? t.size.length / 2 : 2.5);
        if (d < reach && d < bestD) { best = t; bestD = d; }
      }
      if (best) { this.handlers.onPickAgent(best.id); return; }
    }
    const best = this.candidateAt(q, tolerance);
    if (best) this.handlers.onPickCandidate(best);
  }

  // The visible candidate passing nearest to q (within tolerance metres), or null.
  candidateAt(q, tolerance) {
    const p = this.prediction;
    if (!p) return null;
    let best = null, bestD = tolerance;
    const scan = (list, kind) => list.forEach((c, index) => {
      if (!c.states) return;
      if (kind === 'rejected' && this.hiddenReasons.has(c.reason)) return;
      for (let i = 0; i < c.states.x.length; ++i) {
        const d = Math.hypot(c.states.x[i] - q.x, c.states.y[i] - q.y);
        if (d < bestD) { bestD = d; best = { kind, index }; }
      }
    });
    if (this.visible.has('candidates')) scan(p.feasible_candidates, 'feasible');
    if (this.visible.has('rejected')) scan(p.rejected_candidates, 'rejected');
    return best;
  }

  // Hovering shows a candidate in the inspector without selecting it; one scan per frame.
  hover(clientX, clientY) {
    if (this.hoverPending || !this.scene || !this.view || !this.handlers.onHoverCandidate) return;
    this.hoverPending = true;
    requestAnimationFrame(() => {
      this.hoverPending = false;
      const best = this.candidateAt(this.toWorld(clientX, clientY), 6 * this.metresPerPixel());
      const key = best ? best.kind + ':' + best.index : '';
      if (best && key !== this.hoveredKey) this.handlers.onHoverCandidate(best);
      this.hoveredKey = key;
    });
  }

  installInteraction() {
    let drag = null;
    this.svg.addEventListener('pointerdown', (e) => {
      if (!this.view) return;
      drag = { x: e.clientX, y: e.clientY, view: { ...this.view }, moved: false };
      this.svg.setPointerCapture(e.pointerId);
    });
    this.svg.addEventListener('pointermove', (e) => {
      if (!drag) { this.hover(e.clientX, e.clientY); return; }
      const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
      if (Math.abs(dx) + Math.abs(dy) > 3) { drag.moved = true; this.svg.classList.add('dragging'); }
      if (!drag.moved) return;
      const mpp = this.metresPerPixel();
      this.view = { cx: drag.view.cx - dx * mpp, cy: drag.view.cy + dy * mpp, w: drag.view.w };
      this.applyView();
    });
    this.svg.addEventListener('pointerup', (e) => {
      if (!drag) return;
      const wasDrag = drag.moved;
      drag = null;
      this.svg.classList.remove('dragging');
      if (wasDrag) this.handlers.onViewChange(this.view);
      else this.pick(e.clientX, e.clientY);
    });
    this.svg.addEventListener('wheel', (e) => {
      if (!this.view) return;
      e.preventDefault();
      const anchor = this.toWorld(e.clientX, e.clientY);
      const factor = Math.exp(Math.sign(e.deltaY) * 0.15);
      const w = Math.min(5000, Math.max(5, this.view.w * factor));
      const k = w / this.view.w;
      this.view = { cx: anchor.x + (this.view.cx - anchor.x) * k, cy: anchor.y + (this.view.cy - anchor.y) * k, w };
      this.applyView();
      this.handlers.onViewChange(this.view);
    }, { passive: false });
  }
}
