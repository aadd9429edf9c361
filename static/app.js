// The PRIME workbench page: scene list, scene view, constraint sliders built from
// /api/params, candidate inspector, metrics and the failure browser. The whole view state
// lives in the URL hash, so a link reproduces what is on screen.
import { ApiError, getJson, postJson } from './api.js';
import { linePlot } from './plots.js';
import { ParamsPanel } from './params_panel.js';
import { LAYERS, SceneView } from './scene_view.js';

const $ = (id) => document.getElementById(id);
const PAGE_SIZE = 20;
const DEFAULT_LAYERS = LAYERS.filter((l) => !l.optional).map((l) => l.name);

const state = {
  scene: null, target: null, t0: null,
  layers: new Set(DEFAULT_LAYERS), hiddenReasons: new Set(),
  params: {}, view: null,
};
const page = { offset: 0, filter: '', total: 0 };
let sceneDoc = null;
let prediction = null;
let previousFeasible = null;  // keys of the last run's feasible candidates, for the delta
let predictSerial = 0;
let paramsPanel = null;
let playing = null;

// ---------- errors ----------
function showError(error) {
  const field = error instanceof ApiError && error.field ? ` (field: ${error.field})` : '';
  const status = error instanceof ApiError ? `${error.status}: ` : '';
  $('error-text').textContent = `${status}${error.message}${field}`;
  $('error').hidden = false;
}
function clearError() { $('error').hidden = true; }
$('error-close').addEventListener('click', clearError);

// ---------- URL hash ----------
function writeHash() {
  const h = new URLSearchParams();
  if (state.scene) h.set('scene', state.scene);
  if (state.target) h.set('target', state.target);
  if (state.t0 !== null) h.set('t0', state.t0);
  const layers = [...state.layers].sort().join(',');
  if (layers !== [...DEFAULT_LAYERS].sort().join(',')) h.set('layers', layers);
  if (state.hiddenReasons.size) h.set('hide', [...state.hiddenReasons].join(','));
  for (const [k, v] of Object.entries(state.params)) h.set(`p.${k}`, v);
  if (state.view) h.set('view', [state.view.cx, state.view.cy, state.view.w].map((v) => v.toFixed(2)).join(','));
  const text = h.toString();
  if (location.hash.slice(1) !== text) history.replaceState(null, '', `#${text}`);
  updateDownloads();
}

function readHash() {
  const h = new URLSearchParams(location.hash.slice(1));
  state.scene = h.get('scene');
  state.target = h.get('target');
  state.t0 = h.has('t0') ? Number(h.get('t0')) : null;
  state.layers = new Set(h.has('layers') ? h.get('layers').split(',').filter(Boolean) : DEFAULT_LAYERS);
  state.hiddenReasons = new Set(h.has('hide') ? h.get('hide').split(',').filter(Boolean) : []);
  state.params = {};
  for (const [k, v] of h) if (k.startsWith('p.')) state.params[k.slice(2)] = Number(v);
  const view = h.get('view');
  if (view) {
    const [cx, cy, w] = view.split(',').map(Number);
    state.view = [cx, cy, w].every(Number.isFinite) && w > 0 ? { cx, cy, w } : null;
  } else state.view = null;
}

function updateDownloads() {
  const q = new URLSearchParams();
  if (state.scene) q.set('scene', state.scene);
  if (state.target) q.set('target', state.target);
  if (state.t0 !== null) q.set('t0', state.t0);
  const serverLayers = ['drivable', 'map', 'agents', 'paths', 'rejected', 'candidates', 'history', 'gt'];
  if (prediction && prediction.prediction) serverLayers.push('selected');
  q.set('layers', serverLayers.filter((l) => state.layers.has(l)).join(',') || 'map');
  for (const [k, v] of Object.entries(state.params)) q.append('param', `${k}=${v}`);
  for (const [id, ext] of [['download-svg', 'svg'], ['download-png', 'png']]) {
    $(id).href = state.scene ? `/api/figure.${ext}?${q}` : '#';
    $(id).setAttribute('download', `${state.scene || 'figure'}_${state.target || ''}_${state.t0 ?? ''}.${ext}`);
  }
}

// ---------- view ----------
const view = new SceneView($('view'), {
  onPickAgent: (id) => { if (id !== state.target) { state.target = id; state.t0 = clampT0(state.t0); writeHash(); fillTargets(); runPredict(); } },
  onPickCandidate: (selection) => { view.select(selection); showInspector(selection); selectTab('inspector'); },
  onHoverCandidate: (selection) => showInspector(selection),
  onViewChange: (v) => { state.view = v; writeHash(); },
});

function buildLayerToggles() {
  const box = $('layers');
  box.replaceChildren();
  for (const l of LAYERS) {
    const label = document.createElement('label');
    const input = document.createElement('input');
    input.type = 'checkbox';
    input.checked = state.layers.has(l.name);
    input.dataset.layer = l.name;
    input.addEventListener('change', () => {
      if (input.checked) state.layers.add(l.name); else state.layers.delete(l.name);
      view.setLayers(state.layers, state.hiddenReasons);
      buildLegend();
      writeHash();
    });
    label.append(input, ` ${l.label}`);
    box.appendChild(label);
  }
}

function buildLegend() {
  const legend = $('legend');
  legend.replaceChildren();
  const row = (colour, text) => {
    const div = document.createElement('div');
    const i = document.createElement('i');
    i.style.background = colour;
    div.append(i, text);
    legend.appendChild(div);
  };
  for (const l of LAYERS) if (l.name !== 'rejected' && state.layers.has(l.name)) row(l.colour, l.label);
  if (prediction && state.layers.has('rejected')) {
    for (const r of prediction.reasons) {
      const n = prediction.rejected_by_reason[r.name] || 0;
      if (n && !state.hiddenReasons.has(r.name)) row(r.colour, `rejected: ${r.name} (${n})`);
    }
  }
}

// ---------- scene list ----------
async function loadSceneList() {
  try {
    const q = new URLSearchParams({ offset: page.offset, limit: PAGE_SIZE, filter: page.filter });
    const list = await getJson(`/api/scenes?${q}`);
    page.total = list.total;
    const ol = $('scene-list');
    ol.replaceChildren();
    for (const s of list.scenes) {
      const li = document.createElement('li');
      const b = document.createElement('button');
      b.type = 'button';
      b.dataset.scene = s.id;
      b.classList.toggle('active', s.id === state.scene);
      const id = document.createElement('div');
      id.className = 'id';
      id.textContent = s.id;
      const meta = document.createElement('div');
      meta.className = 'meta';
      meta.textContent = s.error ? `error: ${s.error}` : `${s.format} · ${Number(s.duration_s).toFixed(1)} s · ${s.samples} samples`;
      b.append(id, meta);
      b.addEventListener('click', () => openScene(s.id));
      li.appendChild(b);
      ol.appendChild(li);
    }
    const last = Math.min(page.total, page.offset + PAGE_SIZE);
    $('page-info').textContent = page.total ? `${page.offset + 1}–${last} of ${page.total}` : 'no scene matches';
    $('page-prev').disabled = page.offset === 0;
    $('page-next').disabled = last >= page.total;
  } catch (e) { showError(e); }
}
let filterTimer = null;
$('scene-filter').addEventListener('input', () => {
  clearTimeout(filterTimer);
  filterTimer = setTimeout(() => { page.filter = $('scene-filter').value.trim(); page.offset = 0; loadSceneList(); }, 200);
});
$('page-prev').addEventListener('click', () => { page.offset = Math.max(0, page.offset - PAGE_SIZE); loadSceneList(); });
$('page-next').addEventListener('click', () => { page.offset += PAGE_SIZE; loadSceneList(); });

// ---------- scene and sample ----------
function historySteps() {
  const s = state.params['sample.history_s'] ?? specDefault('sample.history_s', 2);
  return Math.round(s / sceneDoc.dt);
}
function futureSteps() {
  const s = state.params['sample.future_s'] ?? specDefault('sample.future_s', 3);
  return Math.round(s / sceneDoc.dt);
}
let specs = [];
function specDefault(name, fallback) {
  const s = specs.find((p) => p.name === name);
  return s ? s.default : fallback;
}
function t0Range() {
  return { min: Math.max(0, historySteps() - 1), max: Math.max(0, sceneDoc.num_steps - futureSteps() - 1) };
}
function clampT0(t0) {
  if (t0 === null || !sceneDoc) return t0;
  const { min, max } = t0Range();
  return Math.min(max, Math.max(min, t0));
}

async function openScene(id, fromHash = false) {
  try {
    stopPlaying();
    sceneDoc = await getJson(`/api/scenes/${encodeURIComponent(id)}`);
    state.scene = id;
    if (!fromHash) {
      const first = sceneDoc.samples[0];
      state.target = first ? first.target : null;
      state.t0 = first ? first.t0 : null;
      state.view = null;
    }
    $('scene-title').textContent = `${sceneDoc.id} · ${sceneDoc.format} · ${sceneDoc.duration_s.toFixed(1)} s`;
    for (const b of document.querySelectorAll('#scene-list button')) b.classList.toggle('active', b.dataset.scene === id);
    previousFeasible = null;
    prediction = null;
    view.setScene(sceneDoc);
    fillTargets();
    writeHash();
    await runPredict({ fit: !state.view });
  } catch (e) { showError(e); }
}

function fillTargets() {
  const select = $('target');
  select.replaceChildren();
  for (const t of sceneDoc.tracks.filter((t) => t.vehicle)) {
    const o = document.createElement('option');
    o.value = t.id;
    o.textContent = `${t.id}${t.role === 'focal' ? ' (focal)' : t.role === 'scored' ? ' (scored)' : ''}`;
    select.appendChild(o);
  }
  if (state.target) select.value = state.target;
  const { min, max } = t0Range();
  const slider = $('t0');
  slider.min = min;
  slider.max = max;
  slider.value = state.t0 ?? min;
  showT0();
}

function showT0() {
  $('t0-label').textContent = state.t0 === null ? '–' : `${state.t0} (${(state.t0 * sceneDoc.dt).toFixed(1)} s)`;
}

$('target').addEventListener('change', () => { state.target = $('target').value; writeHash(); runPredict(); });
let t0Timer = null;
function setT0(t0, immediate = false) {
  if (!sceneDoc) return;
  state.t0 = clampT0(t0);
  $('t0').value = state.t0;
  showT0();
  writeHash();
  clearTimeout(t0Timer);
  if (immediate) return runPredict();
  t0Timer = setTimeout(runPredict, 120);
}
$('t0').addEventListener('input', () => setT0(Number($('t0').value)));

function stopPlaying() { if (playing) { playing = null; $('play').textContent = '▶'; } }
$('play').addEventListener('click', async () => {
  if (playing) return stopPlaying();
  const token = {};
  playing = token;
  $('play').textContent = '❚❚';
  while (playing === token) {
    const { max } = t0Range();
    if (state.t0 >= max) { stopPlaying(); break; }
    await setT0(state.t0 + 1, true);
    await new Promise((r) => setTimeout(r, 150));
  }
});

document.addEventListener('keydown', (e) => {
  const tag = e.target.tagName;
  if ((tag === 'INPUT' && e.target.type !== 'checkbox') || tag === 'SELECT' || tag === 'TEXTAREA') return;
  if (e.key === 'ArrowRight' || e.key === 'ArrowLeft') {
    e.preventDefault();
    setT0((state.t0 ?? 0) + (e.key === 'ArrowRight' ? 1 : -1) * (e.shiftKey ? 10 : 1));
  } else if (e.key === ' ' && tag !== 'BUTTON') {
    e.preventDefault();
    $('play').click();
  } else if (e.key === 'f') {
    view.fit(); state.view = view.view; writeHash();
  }
});

// ---------- prediction ----------
function candidateKey(c) { return `${c.path}|${c.speed_index}|${c.offset_index}`; }

async function runPredict({ fit = false } = {}) {
  if (!state.scene) return;
  const serial = ++predictSerial;
  $('busy').hidden = false;
  try {
    const body = { scene: state.scene, params: state.params };
    if (state.target) body.target = state.target;
    if (state.t0 !== null) body.t0 = state.t0;
    const result = await postJson('/api/predict', body);
    if (serial !== predictSerial) return;  // a newer request superseded this one
    clearError();
    prediction = result;
    state.target = result.target;
    state.t0 = result.t0;
    $('target').value = state.target;
    $('t0').value = state.t0;
    showT0();
    view.setSample(state.target, state.t0);
    view.setPrediction(result);
    window.dispatchEvent(new CustomEvent('prime:prediction', { detail: result }));  // the runs tab draws beside it
    if (fit) { view.fit(); state.view = view.view; } else if (state.view) view.setView(state.view);
    else { view.fit(); state.view = view.view; }
    showCounts(result);
    showReasons(result);
    showMetrics(result);
    buildLegend();
    if (pinned) updateCompare(result).catch(showError);
    $('inspector').replaceChildren();
    $('inspector-empty').hidden = false;
    writeHash();
  } catch (e) {
    if (serial === predictSerial) showError(e);
  } finally {
    if (serial === predictSerial) $('busy').hidden = true;
  }
}

// Compare mode: A is a pinned parameter set, B the current one, on the same sample.
let pinned = null;  // { params, result }
const compareView = new SceneView($('compare-view'), {
  onPickAgent: () => {}, onPickCandidate: () => {}, onViewChange: () => {},
});

async function updateCompare(b) {
  if (!pinned) return;
  const sample = `${b.scene}|${b.target}|${b.t0}`;
  if (pinned.sample !== sample) {
    // The sample moved: run A's parameters on the new sample too.
    const body = { scene: b.scene, target: b.target, t0: b.t0, params: pinned.params };
    pinned.result = await postJson('/api/predict', body);
    pinned.sample = sample;
  }
  const a = pinned.result;
  compareView.setScene(sceneDoc);
  compareView.setSample(b.target, b.t0);
  compareView.setPrediction(a);
  compareView.setLayers(state.layers, state.hiddenReasons);
  if (state.view) compareView.setView(state.view); else compareView.fit();
  const aKeys = new Set(a.feasible_candidates.map(candidateKey));
  const bKeys = new Set(b.feasible_candidates.map(candidateKey));
  let gained = 0, lost = 0;
  for (const k of bKeys) if (!aKeys.has(k)) ++gained;
  for (const k of aKeys) if (!bKeys.has(k)) ++lost;
  const rows = [['feasible', a.counts.feasible, b.counts.feasible], ['candidates', a.counts.candidates, b.counts.candidates],
                ['reachable paths', a.counts.reachable_paths, b.counts.reachable_paths]];
  for (const reason of Object.keys(b.rejected_by_reason)) rows.push([`rejected: ${reason}`, a.rejected_by_reason[reason], b.rejected_by_reason[reason]]);
  for (const [k, label] of [['k1', 'K=1'], ['k6', 'K=6']])
    for (const m of ['minADE', 'minFDE', 'MR'])
      if (a.metrics && b.metrics && a.metrics[k] && b.metrics[k]) rows.push([`${m} (${label})`, a.metrics[k][m], b.metrics[k][m]]);
  if (a.oracle && b.oracle) rows.push(['oracle FDE', a.oracle.fde, b.oracle.fde]);
  const table = document.createElement('table');
  table.innerHTML = '<tr><th></th><th>A (pinned)</th><th>B (current)</th></tr>';
  for (const [name, va, vb] of rows) {
    const tr = table.insertRow();
    for (const v of [name, va, vb]) tr.insertCell().textContent = typeof v === 'number' ? +v.toFixed(3) : String(v ?? '–');
  }
  const delta = table.insertRow();
  delta.insertCell().textContent = 'B vs A';
  Object.assign(delta.insertCell(), { className: 'gain', textContent: `+${gained} gained` });
  Object.assign(delta.insertCell(), { className: 'loss', textContent: `−${lost} lost` });
  const changed = Object.keys({ ...pinned.params, ...state.params })
    .filter((k) => pinned.params[k] !== state.params[k])
    .map((k) => `${k}: ${pinned.params[k] ?? 'default'} → ${state.params[k] ?? 'default'}`);
  const note = document.createElement('p');
  note.className = 'muted';
  note.textContent = changed.length ? `parameters changed: ${changed.join(', ')}` : 'same parameters as A';
  $('compare').replaceChildren(table, note);
}

$('pin-a').addEventListener('click', () => {
  if (!prediction) return;
  pinned = { params: { ...state.params }, result: prediction, sample: `${prediction.scene}|${prediction.target}|${prediction.t0}` };
  $('unpin-a').hidden = false;
  updateCompare(prediction).catch(showError);
});
$('unpin-a').addEventListener('click', () => {
  pinned = null;
  $('unpin-a').hidden = true;
  $('compare').replaceChildren();
  $('compare-view').replaceChildren();
});

function showCounts(p) {
  $('count-feasible').textContent = p.counts.feasible;
  $('count-total').textContent = p.counts.candidates;
  $('count-paths').textContent = `${p.counts.reachable_paths}/${p.counts.paths}`;
  const keys = new Set(p.feasible_candidates.map(candidateKey));
  if (previousFeasible && previousFeasible.sample === `${p.scene}|${p.target}|${p.t0}`) {
    let appeared = 0, vanished = 0;
    for (const k of keys) if (!previousFeasible.keys.has(k)) ++appeared;
    for (const k of previousFeasible.keys) if (!keys.has(k)) ++vanished;
    $('delta').innerHTML = `vs previous run: <span class="added">+${appeared}</span> <span class="removed">−${vanished}</span>`;
  } else {
    $('delta').textContent = '';
  }
  previousFeasible = { sample: `${p.scene}|${p.target}|${p.t0}`, keys };
  // An empty set is an answer about this sample, not an API error.
  if (p.failure) $('delta').textContent = `no candidates: ${p.failure}`;
}

function showReasons(p) {
  const table = document.createElement('table');
  table.innerHTML = '<tr><th>rejected by</th><th class="num">count</th><th>show</th></tr>';
  for (const r of p.reasons) {
    const tr = document.createElement('tr');
    const n = p.rejected_by_reason[r.name] || 0;
    tr.innerHTML = `<td><span class="swatch" style="background:${r.colour}"></span>${r.name}</td><td class="num" data-reason-count="${r.name}">${n}</td>`;
    const td = document.createElement('td');
    const box = document.createElement('input');
    box.type = 'checkbox';
    box.checked = !state.hiddenReasons.has(r.name);
    box.setAttribute('aria-label', `show ${r.name}`);
    box.addEventListener('change', () => {
      if (box.checked) state.hiddenReasons.delete(r.name); else state.hiddenReasons.add(r.name);
      view.setLayers(state.layers, state.hiddenReasons);
      buildLegend();
      writeHash();
    });
    td.appendChild(box);
    tr.appendChild(td);
    table.appendChild(tr);
  }
  const total = document.createElement('tr');
  total.innerHTML = `<td><b>feasible</b></td><td class="num"><b>${p.counts.feasible}</b></td><td></td>`;
  table.appendChild(total);
  $('reasons').replaceChildren(table);
}

function kvTable(rows) {
  const table = document.createElement('table');
  for (const [k, v] of rows) {
    const tr = document.createElement('tr');
    const a = document.createElement('td');
    a.textContent = k;
    const b = document.createElement('td');
    b.className = 'num';
    b.textContent = typeof v === 'number' ? String(+v.toFixed(3)) : v;  // the API sends full precision
    tr.append(a, b);
    table.appendChild(tr);
  }
  return table;
}

function showMetrics(p) {
  const box = $('metrics');
  box.replaceChildren();
  const h = (text) => { const e = document.createElement('h3'); e.textContent = text; box.appendChild(e); };
  h('Evaluator');
  if (p.metrics && !p.metrics.error) {
    box.appendChild(kvTable([
      ['minADE (K=1)', p.metrics.k1.minADE], ['minFDE (K=1)', p.metrics.k1.minFDE], ['MR (K=1)', p.metrics.k1.MR],
      ['minADE (K=6)', p.metrics.k6.minADE], ['minFDE (K=6)', p.metrics.k6.minFDE], ['MR (K=6)', p.metrics.k6.MR],
    ]));
  } else {
    const note = document.createElement('p');
    note.className = 'muted';
    note.textContent = p.metrics && p.metrics.error ? p.metrics.error : p.model.message || 'no metrics for this sample';
    box.appendChild(note);
  }
  h('Oracle (best feasible candidate)');
  box.appendChild(p.oracle ? kvTable([['ADE', p.oracle.ade], ['FDE', p.oracle.fde], ['miss', p.oracle.miss ? 'yes' : 'no']])
    : Object.assign(document.createElement('p'), { textContent: 'no feasible candidate or no ground truth', className: 'muted' }));
  h('Generator');
  box.appendChild(kvTable([
    ['candidates', p.counts.candidates], ['feasible', p.counts.feasible], ['paths (reachable)', `${p.counts.paths} (${p.counts.reachable_paths})`],
    ['speed at t0', `${p.state.speed} m/s`],
    ['generator ms', p.timing_ms.total], ['evaluator ms', p.timing_ms.evaluator], ['server ms', p.server_ms],
  ]));
  const badge = $('model-status');
  badge.textContent = p.model.loaded ? `model: ${p.model.path}` : 'no model: candidates only';
  badge.classList.toggle('ok', p.model.loaded);
  badge.title = p.model.message || '';
}

function showInspector(selection) {
  const c = view.candidate(selection);
  const box = $('inspector');
  box.replaceChildren();
  if (!c) return;
  $('inspector-empty').hidden = true;
  const rows = [
    ['status', c.feasible ? 'feasible' : `rejected: ${c.reason}`],
    ['path', c.path], ['end speed v_i', `${c.end_speed} m/s`], ['end offset d_j', `${c.end_offset} m`],
    ['speed profile', c.speed_index], ['offset profile', c.offset_index],
  ];
  if (!c.feasible) rows.push(['fails at step', `${c.reject_step} (t = ${c.reject_t} s)`]);
  if (selection.kind === 'feasible' && prediction.prediction) {
    const score = prediction.prediction.scores[selection.index];
    const rank = prediction.prediction.trajectories.findIndex((t) => t.candidate_index === selection.index);
    rows.push(['score', score !== undefined ? score.toExponential(3) : '–']);
    rows.push(['selected rank', rank >= 0 ? `${rank + 1} of ${prediction.prediction.k}` : 'not selected']);
  } else if (selection.kind === 'feasible') {
    rows.push(['score', 'no model loaded']);
  }
  box.appendChild(kvTable(rows));
  if (!c.states) return;
  const L = prediction.limits;
  const reject = c.feasible ? -1 : c.reject_step;
  box.appendChild(linePlot({ title: 'speed', unit: 'm/s', t: c.states.t, series: c.states.v, limits: [L.max_speed], rejectIndex: reject }));
  box.appendChild(linePlot({ title: 'acceleration', unit: 'm/s²', t: c.states.t, series: c.states.a, limits: [L.max_accel, -L.max_accel], rejectIndex: reject }));
  box.appendChild(linePlot({ title: 'curvature', unit: '1/m', t: c.states.t, series: c.states.kappa, limits: [L.max_curvature, -L.max_curvature], rejectIndex: reject }));
}

// ---------- tabs ----------
function selectTab(name) {
  for (const b of document.querySelectorAll('.tabs button')) b.setAttribute('aria-selected', String(b.dataset.tab === name));
  for (const s of document.querySelectorAll('.tab')) s.hidden = s.id !== `tab-${name}`;
  // The comparison view can only size itself once its tab is shown.
  if (name === 'compare' && pinned && prediction) updateCompare(prediction).catch(showError);
}
for (const b of document.querySelectorAll('.tabs button')) b.addEventListener('click', () => selectTab(b.dataset.tab));

// ---------- constraints ----------
let paramTimer = null;
function onParamChange(name, value) {
  if (value === undefined) delete state.params[name]; else state.params[name] = value;
  writeHash();
  clearTimeout(paramTimer);
  paramTimer = setTimeout(() => {
    if (sceneDoc) { fillTargets(); runPredict(); }
  }, 150);
}
$('reset-params').addEventListener('click', () => {
  state.params = {};
  paramsPanel.setValues({});
  writeHash();
  runPredict();
});

// ---------- failures ----------
$('failure-form').addEventListener('submit', async (e) => {
  e.preventDefault();
  const request = { metric: $('failure-metric').value, threshold: Number($('failure-threshold').value), params: { ...state.params } };
  try {
    const started = await postJson('/api/failures', request);
    for (;;) {
      const job = await getJson(`/api/jobs/${started.job}`);
      const pr = job.progress;
      $('failure-progress').textContent = `${job.state}: ${pr.scenes_done}/${pr.scenes_total} scenes, ${pr.samples_done} samples`;
      if (job.state !== 'running') { showFailures(job); break; }
      await new Promise((r) => setTimeout(r, 400));
    }
  } catch (err) { showError(err); }
});

function showFailures(job) {
  const ol = $('failure-list');
  ol.replaceChildren();
  if (job.summary) {
    $('failure-progress').textContent = `${job.summary.above_threshold} of ${job.summary.samples} samples with ${job.metric} ≥ ${job.threshold} (mean ${+job.summary.mean.toFixed(3)})`;
  }
  for (const row of job.worst || []) {
    const li = document.createElement('li');
    const b = document.createElement('button');
    b.type = 'button';
    b.textContent = `${+row.value.toFixed(3)}  ${row.scene.slice(0, 8)}… ${row.target} @${row.t0}`;
    b.title = `${row.scene} target ${row.target} t0 ${row.t0}`;
    b.addEventListener('click', async () => {
      state.target = row.target;
      state.t0 = row.t0;
      state.view = null;
      await openScene(row.scene, true);
    });
    li.appendChild(b);
    ol.appendChild(li);
  }
}

$('copy-link').addEventListener('click', async () => {
  try { await navigator.clipboard.writeText(location.href); } catch { showError(new Error(`copy this link: ${location.href}`)); }
});

window.addEventListener('hashchange', async () => {
  const before = JSON.stringify({ s: state.scene, t: state.target, t0: state.t0, p: state.params });
  readHash();
  if (paramsPanel) paramsPanel.setValues(state.params);
  buildLayerToggles();
  view.setLayers(state.layers, state.hiddenReasons);
  if (state.view) view.setView(state.view);
  if (JSON.stringify({ s: state.scene, t: state.target, t0: state.t0, p: state.params }) !== before && state.scene) {
    await openScene(state.scene, true);
  }
});

// ---------- start ----------
async function start() {
  readHash();
  buildLayerToggles();
  view.setLayers(state.layers, state.hiddenReasons);
  try {
    const catalog = await getJson('/api/params');
    specs = catalog.params;
    paramsPanel = new ParamsPanel($('params'), specs, catalog.groups, onParamChange);
    paramsPanel.setValues(state.params);
    const health = await getJson('/api/health');
    const badge = $('model-status');
    badge.textContent = health.model.loaded ? `model: ${health.model.path}` : 'no model: candidates only';
    badge.classList.toggle('ok', health.model.loaded);
    badge.title = health.model.message || '';
  } catch (e) { showError(e); }
  await loadSceneList();
  if (state.scene) {
    await openScene(state.scene, true);
    if (state.view) view.setView(state.view);
  }
  document.body.dataset.ready = 'true';
}
start();
