// Small SVG line plots for the candidate inspector: one state variable over time, the
// declared limits as dashed lines, the failing step marked.
const NS = 'http://www.w3.org/2000/svg';

function el(name, attrs, parent) {
  const node = document.createElementNS(NS, name);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  if (parent) parent.appendChild(node);
  return node;
}

// series: numbers over times t; limits: values drawn as dashed lines; rejectIndex: step or -1.
export function linePlot({ title, unit, t, series, limits = [], rejectIndex = -1 }) {
  const W = 300, H = 110, L = 38, R = 6, T = 16, B = 18;
  const svg = el('svg', { viewBox: `0 0 ${W} ${H}`, class: 'plot', role: 'img', 'aria-label': title });
  const values = series.concat(limits).filter(Number.isFinite);
  let lo = Math.min(...values), hi = Math.max(...values);
  if (!(hi > lo)) { lo -= 1; hi += 1; }
  const pad = (hi - lo) * 0.08; lo -= pad; hi += pad;
  const t0 = t[0] ?? 0, t1 = t[t.length - 1] ?? 1;
  const x = (v) => L + ((v - t0) / ((t1 - t0) || 1)) * (W - L - R);
  const y = (v) => T + (1 - (v - lo) / (hi - lo)) * (H - T - B);
  el('text', { x: L, y: 11, 'font-size': 10, fill: '#1d232b' }, svg).textContent = `${title} (${unit})`;
  for (const v of [lo + pad, hi - pad]) {
    el('text', { x: L - 3, y: y(v) + 3, 'font-size': 9, 'text-anchor': 'end', fill: '#6b7480' }, svg).textContent = v.toFixed(2);
  }
  el('text', { x: W - R, y: H - 5, 'font-size': 9, 'text-anchor': 'end', fill: '#6b7480' }, svg).textContent = `${t1.toFixed(1)} s`;
  el('line', { x1: L, y1: T, x2: L, y2: H - B, stroke: '#ccd' }, svg);
  el('line', { x1: L, y1: H - B, x2: W - R, y2: H - B, stroke: '#ccd' }, svg);
  for (const limit of limits) {
    el('line', { x1: L, x2: W - R, y1: y(limit), y2: y(limit), stroke: '#c62828', 'stroke-dasharray': '4 3', 'stroke-width': 1 }, svg);
  }
  const points = series.map((v, i) => `${x(t[i]).toFixed(1)},${y(v).toFixed(1)}`).join(' ');
  el('polyline', { points, fill: 'none', stroke: '#2f6fde', 'stroke-width': 1.5 }, svg);
  if (rejectIndex >= 0 && rejectIndex < t.length) {
    el('line', { x1: x(t[rejectIndex]), x2: x(t[rejectIndex]), y1: T, y2: H - B, stroke: '#ff8f00', 'stroke-width': 1.5 }, svg);
    el('circle', { cx: x(t[rejectIndex]), cy: y(series[rejectIndex]), r: 3, fill: '#ff8f00' }, svg);
  }
  return svg;
}
