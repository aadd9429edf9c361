// The PRIME workbench page: scene list, scene view, constraint sliders built from
// /api/params, candidate inspector, metrics and the failure browser. The whole view state
// (scene, sample, layers, tunables, pan/zoom, open tab, compare pin, selected candidate)
// lives in the URL hash, so a link reproduces what is on screen.
import { ApiError, getJson, postJson, predict } from './api.js';
import { linePlot } from './plots.js';
import { ParamsPanel } from './params_panel.js';
import { LAYERS, SceneView } from './scene_view.js';

const $ = (id) => document.getElementById(id);
const PAGE_SIZE = 20;
const DEFAULT_LAYERS = LAYERS.filter((l) => !l.optional).map((l) => l.name);
// The tabs index.html declares (a tab added there is known to the URL with no edit here).
const TABS = [...document.querySelectorAll('.tabs button[data-tab]')].map((b) => b.dataset.tab);
const PLAY_STEPS_PER_S = 10;  // the benchmark grid's rate
const PREFETCH = 6;           // frames fetched ahead while playing
// The state columns the map draws (web/workbench.h PredictRequest::state_fields): a reply
// carries only these unless a candidate is selected, whose inspector plots the others
// (a third of the bytes to make, move and decode). A playback frame also leaves out the
// evaluator (PredictRequest::score).
const VIEW_FIELDS = ['x', 'y'];

const state = {
  scene: null, target: null, t0: null,
  layers: new Set(DEFAULT_LAYERS), hiddenReasons: new Set(),
  params: {}, view: null,
  tab: 'constraints',
  pin: null,        // the pinned parameters (A) of the compare tab, or null
  selection: null,  // {path, speed_index, offset_index}: a candidate's identity
};
const page = { offset: 0, filter: '', total: 0 };
let sceneDoc = null;
let prediction = null;
let previousFeasible = null;  // keys of the last run's feasible candidates, for the delta
let predictSerial = 0;
let paramsPanel = null;
let playing = null;
let specs = [];
let lastFailures = null;

// ---------- errors and notes ----------
function showError(error) {
  const field = error instanceof ApiError && error.field ? ` (field: ${error.field})` : '';
  const status = error instanceof ApiError ? `${error.status}: ` : '';
  $('error-text').textContent = `${status}${error.message}${field}`;
  $('error').hidden = false;
}
function clearError() { $('error').hidden = true; }
$('error-close').addEventListener('click', clearError);
// A word about the page itself (a URL value reset, a selection cleared): shown until dismissed.
function showNote(text) {
  $('note-text').textContent = text;
  $('note').hidden = !text;
}
$('note-close').addEventListener('click', () => showNote(''));

// ---------- URL hash ----------
const identityText = (s) => `${s.path}.${s.speed_index}.${s.offset_index}`;
function identityOf(text) {
  const parts = String(text).split('.').map(Number);
  return parts.length === 3 && parts.every(Number.isInteger) && parts.every((v) => v >= 0)
    ? { path: parts[0], speed_index: parts[1], offset_index: parts[2] } : null;
}
const paramsText = (params) => Object.entries(params).map(([k, v]) => `${k}:${v}`).join(';');
function paramsOf(text) {
  const out = {};
  for (const item of String(text).split(';').filter(Boolean)) {
    const i = item.lastIndexOf(':');
    out[item.slice(0, i)] = Number(item.slice(i + 1));
  }
  return out;
}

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
  if (state.tab !== 'constraints') h.set('tab', state.tab);
  if (state.pin) h.set('pin', paramsText(state.pin));
  if (state.selection) h.set('sel', identityText(state.selection));
  const text = h.toString();
  if (location.hash.slice(1) !== text) history.replaceState(null, '', `#${text}`);
  updateDownloads();
}

function readHash() {
  const h = new URLSearchParams(location.hash.slice(1));
  state.scene = h.get('scene');
  state.target = h.get('target');
  state.t0 = h.has('t0') && /^\d+$/.test(h.get('t0')) ? Number(h.get('t0')) : null;
  state.layers = new Set(h.has('layers') ? h.get('layers').split(',').filter(Boolean) : DEFAULT_LAYERS);
  state.hiddenReasons = new Set(h.has('hide') ? h.get('hide').split(',').filter(Boolean) : []);
  state.params = {};
  for (const [k, v] of h) if (k.startsWith('p.')) state.params[k.slice(2)] = v === '' ? NaN : Number(v);
  const view = h.get('view');
  if (view) {
    const [cx, cy, w] = view.split(',').map(Number);
    state.view = [cx, cy, w].every(Number.isFinite) && w > 0 ? { cx, cy, w } : null;
  } else state.view = null;
  state.tab = TABS.includes(h.get('tab')) ? h.get('tab') : 'constraints';
  state.pin = h.has('pin') ? paramsOf(h.get('pin')) : null;
  state.selection = h.has('sel') ? identityOf(h.get('sel')) : null;
}

// Why a tunable's value cannot be used, or '' when it can.
function paramProblem(name, value) {
  const spec = specs.find((s) => s.name === name);
  if (!spec) return `${name} is not a tunable`;
  if (!Number.isFinite(value)) return `${name} expects a number`;
  if (value < spec.min || value > spec.max) return `${name} = ${value} is outside [${spec.min}, ${spec.max}]${spec.unit ? ' ' + spec.unit : ''}`;
  if ((spec.integer || spec.unit === 'bool') && !Number.isInteger(value)) return `${name} = ${value} must be a whole number`;
  return '';
}

// Tunables from the URL checked against /api/params: a bad one is reset to its default, and
// the page says which and why (the slider never shows one value while the page sends another).
function checkParams(params, where) {
  const problems = [];
  for (const [name, value] of Object.entries(params)) {
    const problem = paramProblem(name, value);
    if (!problem) continue;
    const spec = specs.find((s) => s.name === name);
    problems.push(`${problem}: reset to ${spec ? `the default ${spec.default}` : 'nothing (ignored)'}`);
    delete params[name];
  }
  return problems.length ? `The link's ${where}: ${problems.join('; ')}.` : '';
}

function updateDownloads() {
  const q = new URLSearchParams();
  if (state.scene) q.set('scene', state.scene);
  if (state.target) q.set('target', state.target);
  if (state.t0 !== null) q.set('t0', state.t0);
  // Every layer shown, the evaluator's two (selected K, scores) where this reply has them, and
  // the rejection reasons hidden on screen left out of the figure too.
  const scored = prediction && prediction.prediction;
  const serverLayers = LAYERS.map((l) => l.name).filter((l) => (l !== 'selected' && l !== 'scores') || scored);
  q.set('layers', serverLayers.filter((l) => state.layers.has(l)).join(',') || 'map');
  if (state.hiddenReasons.size && state.layers.has('rejected')) q.set('hide', [...state.hiddenReasons].sort().join(','));
  for (const [k, v] of Object.entries(state.params)) q.append('param', `${k}=${v}`);
  // Exactly what is on screen: the view's centre and width, at the canvas's size, no legend.
  if (state.view) {
    const { width, height } = view.size();
    q.set('view', [state.view.cx, state.view.cy, state.view.w].map((v) => v.toFixed(3)).join(','));
    q.set('size', `${Math.min(4096, width)}x${Math.min(4096, height)}`);
    q.set('no-legend', '1');
  }
  for (const [id, ext] of [['download-svg', 'svg'], ['download-png', 'png']]) {
    $(id).href = state.scene ? `/api/figure.${ext}?${q}` : '#';
    $(id).setAttribute('download', `${state.scene || 'figure'}_${state.target || ''}_${state.t0 ?? ''}.${ext}`);
  }
}

// ---------- view ----------
const view = new SceneView($('view'), {
  onPickAgent: (id) => {
    if (id === state.target) return;
    stopPlaying();
    state.target = id;
    state.t0 = clampT0(state.t0);
    writeHash(); fillTargets(); runPredict();
  },
  onPickCandidate: (selection) => { selectCandidate(selection); selectTab('inspector'); },
  onHoverCandidate: (selection, x, y) => showTooltip(selection, x, y),
  onViewChange: (v) => { state.view = v; writeHash(); },
});
window.workbench = { view, state };  // for the browser test and the benchmark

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
  if (methodsShown) for (const m of methodsShown.methods) if (m.trajectories) row(METHOD_COLOURS[m.name] || '#444', `method: ${m.name}`);
  if (prediction && state.layers.has('rejected')) {
    for (const r of prediction.reasons) {
      const n = prediction.rejected_by_reason[r.name] || 0;
      if (n && !state.hiddenReasons.has(r.name)) row(r.colour, `rejected: ${r.name} (${n})`);
    }
  }
  if (pinned) { row('#1a7f37', 'gained vs A'); row('#c62828', 'lost vs A'); }
}

// The hover tooltip: what a candidate is, where it ends, and how it fared.
function showTooltip(selection, clientX, clientY) {
  const tip = $('tooltip');
  const c = view.candidate(selection);
  if (!c) { tip.hidden = true; return; }
  const lines = [`path ${c.path} · speed #${c.speed_index} · offset #${c.offset_index}`,
    `end speed ${c.end_speed} m/s · end offset ${c.end_offset} m`];
  if (c.feasible) {
    const p = prediction.prediction;
    if (p) {
      const rank = p.trajectories.findIndex((t) => t.candidate_index === selection.index);
      const score = p.scores[selection.index];
      lines.push(`score ${score !== undefined ? score.toExponential(2) : '–'} · ${rank >= 0 ? `selected rank ${rank + 1} of ${p.k}` : `score rank ${scoreRank(selection.index)} of ${p.scores.length}`}`);
    } else lines.push('feasible (no model: no score)');
  } else {
    lines.push(`rejected: ${c.reason} at step ${c.reject_step} (t = ${c.reject_t} s)`);
  }
  tip.textContent = lines.join('\n');
  const wrap = $('view-wrap').getBoundingClientRect();
  tip.style.left = `${clientX - wrap.left + 14}px`;
  tip.style.top = `${clientY - wrap.top + 14}px`;
  tip.hidden = false;
}
function scoreRank(index) {
  const scores = prediction.prediction.scores;
  let rank = 1;
  for (const s of scores) if (s > scores[index]) ++rank;
  return rank;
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
    return list;
  } catch (e) { showError(e); return null; }
}
let filterTimer = null;
$('scene-filter').addEventListener('input', () => {
  clearTimeout(filterTimer);
  filterTimer = setTimeout(() => { page.filter = $('scene-filter').value.trim(); page.offset = 0; loadSceneList(); }, 200);
});
$('page-prev').addEventListener('click', () => { page.offset = Math.max(0, page.offset - PAGE_SIZE); loadSceneList(); });
$('page-next').addEventListener('click', () => { page.offset += PAGE_SIZE; loadSceneList(); });

// ---------- scene and sample ----------
// Where samples can be cut (server: /api/scenes/{id}, on the 10 Hz grid): the t0 range of
// the current target, or of the scene when the target has none.
function t0Range() {
  const s = sceneDoc && sceneDoc.sampling;
  if (!s || !s.t0_range) return null;
  const t = s.targets.find((x) => x.id === state.target);
  return t ? { min: t.t0_min, max: t.t0_max } : { min: s.t0_range.min, max: s.t0_range.max };
}
function clampT0(t0) {
  const range = t0Range();
  if (t0 === null || !range) return t0;
  return Math.min(range.max, Math.max(range.min, t0));
}
const SAMPLE_GROUP = 'sample.';
function sampleQuery() {
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(state.params)) if (k.startsWith(SAMPLE_GROUP)) q.set(`p.${k}`, v);
  return q.toString();
}
let samplingKey = '';
async function refreshSampling() {
  const key = `${state.scene}?${sampleQuery()}`;
  if (!sceneDoc || key === samplingKey) return;
  sceneDoc.sampling = await getJson(`/api/scenes/${encodeURIComponent(state.scene)}/samples?${sampleQuery()}`);
  sceneDoc.samples = sceneDoc.sampling.samples;
  samplingKey = key;
}

async function openScene(id, fromHash = false) {
  try {
    stopPlaying();
    sceneDoc = await getJson(`/api/scenes/${encodeURIComponent(id)}`);
    samplingKey = `${id}?`;
    state.scene = id;
    await refreshSampling();
    if (!fromHash) {
      const first = sceneDoc.samples[0];
      state.target = first ? first.target : null;
      state.t0 = first ? first.t0 : null;
      state.view = null;
      state.selection = null;
    }
    $('scene-title').textContent = `${sceneDoc.id} · ${sceneDoc.format} · ${sceneDoc.duration_s.toFixed(1)} s`;
    for (const b of document.querySelectorAll('#scene-list button')) b.classList.toggle('active', b.dataset.scene === id);
    previousFeasible = null;
    prediction = null;
    view.setScene(sceneDoc);
    fillTargets();
    writeHash();
    if (!showSampleHint()) await runPredict({ fit: !state.view });
    else { view.setSample(state.target, state.t0 ?? 0); view.fit(); state.view = view.view; writeHash(); }
  } catch (e) { showError(e); }
}

// A scene no sample can be cut from (too short for history + future, nothing moves...):
// says which tunables would make it usable, instead of an error about target and t0.
function showSampleHint() {
  const s = sceneDoc.sampling;
  const unusable = !s.usable && !(state.target && state.t0 !== null && s.t0_range);
  $('sample-hint').textContent = unusable ? s.hint || 'no sample with these settings' : '';
  $('sample-hint').hidden = !unusable;
  $('t0').disabled = !s.t0_range;
  return unusable;
}

function fillTargets() {
  const select = $('target');
  select.replaceChildren();
  const usable = new Set(sceneDoc.sampling.targets.map((t) => t.id));
  for (const t of sceneDoc.tracks.filter((t) => t.vehicle)) {
    const o = document.createElement('option');
    o.value = t.id;
    o.textContent = `${t.id}${t.role === 'focal' ? ' (focal)' : t.role === 'scored' ? ' (scored)' : ''}${usable.has(t.id) ? '' : ' (no full window)'}`;
    select.appendChild(o);
  }
  if (state.target) select.value = state.target;
  const range = t0Range() || { min: 0, max: 0 };
  const slider = $('t0');
  slider.min = range.min;
  slider.max = range.max;
  slider.value = state.t0 ?? range.min;
  showT0();
}

function showT0() {
  const dt = sceneDoc && sceneDoc.sampling ? sceneDoc.sampling.dt : 0.1;
  $('t0-label').textContent = state.t0 === null ? '–' : `${state.t0} (${(state.t0 * dt).toFixed(1)} s)`;
}

$('target').addEventListener('change', () => {
  stopPlaying();
  state.target = $('target').value;
  state.t0 = clampT0(state.t0);
  fillTargets();
  writeHash();
  runPredict();
});
function setT0(t0) {
  if (!sceneDoc) return;
  state.t0 = clampT0(t0);
  $('t0').value = state.t0;
  showT0();
  writeHash();
  return runPredict();
}
$('t0').addEventListener('input', () => { stopPlaying(); setT0(Number($('t0').value)); });

// ---------- playback: 10 steps/s with the next steps fetched ahead ----------
// The evaluator costs about 36 ms of CPU a step, and one padded forward pass over six steps
// costs as much as six (bench/web_bench.cpp BM_PlaybackScoring): on a loaded 2-core machine
// it cannot keep up with the data's 10 Hz. So playback shows frames at 10 steps/s from the
// generator alone (a millisecond of server work), fetched PREFETCH ahead, and a step's
// scored reply (the K picks, metrics) wherever it has arrived before that step is shown: one
// scored request at a time (the other worker stays free for frames), aimed at the step it
// can reach in time. The server caches the scored replies, so a second pass is scored
// throughout; on stopping, the shown step is fetched scored and in full.
const ahead = new Map();  // request key -> Promise of the reply
function requestBody(t0, params = state.params) {
  const body = { scene: state.scene, params };
  if (state.target) body.target = state.target;
  if (t0 !== null && t0 !== undefined) body.t0 = t0;
  return body;
}
// What the main view asks for: every column while the inspector shows a candidate.
const viewBody = (t0) => (state.selection ? requestBody(t0) : { ...requestBody(t0), state_fields: VIEW_FIELDS });
const frameBody = (t0) => ({ ...requestBody(t0), score: false, state_fields: VIEW_FIELDS });
function fetchAhead(body) {
  const key = JSON.stringify(body);
  if (!ahead.has(key)) {
    const p = predict(body);
    p.catch(() => ahead.delete(key));
    ahead.set(key, p);
    if (ahead.size > 24) ahead.delete(ahead.keys().next().value);  // replies of 8,000 candidates are tens of MB decoded
  }
  return ahead.get(key);
}
function stopPlaying() {
  if (!playing) return;
  const token = playing;
  playing = null;
  $('play').textContent = '▶';
  document.body.dataset.playing = 'false';
  // A frame on screen: show the step scored, with every state column (the inspector's plots).
  if (token.frameShown) runPredict();
}
// The scoring side of playback: one scored request at a time, for the first step not yet
// shown that it can reach, judged by how long the last scored reply took. It waits while
// the frames run late: on a machine too busy for both, the 10 Hz frames come first.
async function scoreAhead(token, range) {
  let latency = 300;
  while (playing === token) {
    if (performance.now() - token.lateAt < 1000) { await new Promise((r) => setTimeout(r, 100)); continue; }
    const lead = Math.max(1, Math.ceil(latency / (1000 / PLAY_STEPS_PER_S)));
    const t0 = Math.min(range.max, state.t0 + lead);
    if (token.scored.has(t0)) { await new Promise((r) => setTimeout(r, 20)); continue; }
    const start = performance.now();
    try {
      const reply = await fetchAhead(viewBody(t0));
      token.scored.set(t0, reply);
    } catch { return; }
    latency = performance.now() - start;
    if (t0 >= range.max) return;
  }
}
$('play').addEventListener('click', async () => {
  if (playing) return stopPlaying();
  const range = t0Range();
  if (!range) return;
  const token = { steps: 0, scoredSteps: 0, started: performance.now(), scored: new Map(), frameShown: false, lateAt: -Infinity };
  playing = token;
  window.workbench.playback = token;
  $('play').textContent = '❚❚';
  document.body.dataset.playing = 'true';
  if (state.t0 >= range.max) state.t0 = range.min;
  if (prediction && prediction.prediction) scoreAhead(token, range);
  let due = performance.now();
  while (playing === token) {
    const t0 = state.t0 + 1;
    if (t0 > range.max) { stopPlaying(); break; }
    for (let k = 0; k < PREFETCH && t0 + k <= range.max; ++k) fetchAhead(frameBody(t0 + k));
    let result;
    try { result = await fetchAhead(frameBody(t0)); } catch (e) { showError(e); stopPlaying(); break; }
    if (playing !== token) break;
    // On the 10 Hz clock: a step late by less than a step is caught up on the next ones;
    // later than that, the clock restarts from now (no burst of steps after a stall).
    due += 1000 / PLAY_STEPS_PER_S;
    const wait = due - performance.now();
    if (wait > 0) await new Promise((r) => setTimeout(r, wait));
    else {
      token.lateAt = performance.now();
      if (-wait > 1000 / PLAY_STEPS_PER_S) due = performance.now();
    }
    if (playing !== token) break;
    const scored = token.scored.get(t0);
    ++predictSerial;  // a slider request still in flight must not overwrite the playback
    showPrediction(scored || result, {});
    token.frameShown = !scored;
    token.steps += 1;
    if (scored) token.scoredSteps += 1;
    token.lastShown = performance.now();
    if (token.steps === 1) token.firstShown = token.lastShown;
  }
});

document.addEventListener('keydown', (e) => {
  const tag = e.target.tagName;
  if ((tag === 'INPUT' && e.target.type !== 'checkbox') || tag === 'SELECT' || tag === 'TEXTAREA') return;
  if (e.key === 'ArrowRight' || e.key === 'ArrowLeft') {
    e.preventDefault();
    stopPlaying();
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

// One request in flight at a time: a change while one runs is sent the moment it returns
// (with the state as it is then), so a slider drag costs one round trip per answer and no
// fixed debounce delay.
let inFlight = false;
let again = null;
async function runPredict({ fit = false } = {}) {
  if (!state.scene) return;
  if (inFlight) { again = { fit: fit || (again && again.fit) }; return; }
  inFlight = true;
  const serial = ++predictSerial;
  $('busy').hidden = false;
  document.body.dataset.busy = 'true';
  try {
    const result = await fetchAhead(viewBody(state.t0));
    if (serial === predictSerial && !again) showPrediction(result, { fit });
  } catch (e) {
    if (serial === predictSerial && !again) showError(e);
  } finally {
    inFlight = false;
    if (again) {
      const next = again;
      again = null;
      runPredict(next);
    } else if (serial === predictSerial) { $('busy').hidden = true; document.body.dataset.busy = 'false'; }
  }
}

function showPrediction(result, { fit = false }) {
  clearError();
  $('sample-hint').hidden = true;
  prediction = result;
  state.target = result.target;
  state.t0 = result.t0;
  $('target').value = state.target;
  $('t0').value = state.t0;
  showT0();
  view.setSample(state.target, state.t0);
  view.setPrediction(result);
  window.dispatchEvent(new CustomEvent('prime:prediction', { detail: result }));  // the runs tab draws beside it
  if (fit || !state.view) { view.fit(); state.view = view.view; } else view.setView(state.view);
  showCounts(result);
  showReasons(result);
  showMetrics(result);
  followSelection(result);
  if (pinned) updateCompare(result).catch(showError);
  else view.setDelta(null);
  // Methods on the map follow the sample (not every playback frame: on stopping).
  if (methodsShown) {
    if (`${result.scene}|${result.target}|${result.t0}` !== $('method-results').dataset.sample) view.setMethods(null);
    if (!playing) runMethods();
  }
  buildLegend();
  writeHash();
  const drawn = Number(document.body.dataset.drawn || 0) + 1;
  if (drawn === 1) performance.mark('prime-first-prediction');
  document.body.dataset.drawn = String(drawn);
}

// The selection is a candidate's identity (path, speed index, offset index): after any
// change it follows that candidate into the new set, or is cleared with a word.
function findCandidate(p, identity) {
  for (const kind of ['feasible', 'rejected']) {
    const list = p[`${kind}_candidates`];
    const index = list.findIndex((c) => c.path === identity.path && c.speed_index === identity.speed_index && c.offset_index === identity.offset_index);
    if (index >= 0) return { kind, index };
  }
  return null;
}
function followSelection(p) {
  if (!state.selection) { view.select(null); showInspector(null); return; }
  const found = findCandidate(p, state.selection);
  if (found) {
    view.select(found);
    showInspector(found);
  } else {
    showNote(`Selection cleared: candidate path ${state.selection.path}, speed #${state.selection.speed_index}, offset #${state.selection.offset_index} is not in this candidate set.`);
    state.selection = null;
    view.select(null);
    showInspector(null);
  }
}
function selectCandidate(selection) {
  const c = view.candidate(selection);
  state.selection = c ? { path: c.path, speed_index: c.speed_index, offset_index: c.offset_index } : null;
  view.select(c ? selection : null);
  showInspector(c ? selection : null);
  writeHash();
  // The reply on screen has positions only: fetch the sample with every column for the plots.
  if (c && c.states && !c.states.t) { stopPlaying(); runPredict(); }
}

// Compare mode: A is a pinned parameter set, B the current one, on the same sample.
let pinned = null;  // { params, result, sample }
const compareView = new SceneView($('compare-view'), {
  onPickAgent: () => {}, onPickCandidate: () => {}, onViewChange: () => {},
});

let compareSerial = 0;
async function updateCompare(b) {
  if (!pinned) return;
  const serial = ++compareSerial;
  const sample = `${b.scene}|${b.target}|${b.t0}`;
  $('compare-busy').hidden = false;
  document.body.dataset.compareBusy = 'true';
  try {
    if (pinned.sample !== sample) {
      // The sample moved: run A's parameters on the new sample too.
      const result = await fetchAhead({ scene: b.scene, target: b.target, t0: b.t0, params: pinned.params, state_fields: VIEW_FIELDS });
      if (serial !== compareSerial) return;
      pinned.result = result;
      pinned.sample = sample;
    }
    showCompare(pinned.result, b);
  } finally {
    if (serial === compareSerial) { $('compare-busy').hidden = true; document.body.dataset.compareBusy = 'false'; }
  }
}

function showCompare(a, b) {
  compareView.setScene(sceneDoc);
  compareView.setSample(b.target, b.t0);
  compareView.setPrediction(a);
  compareView.setLayers(state.layers, state.hiddenReasons);
  if (state.view) compareView.setView(state.view); else compareView.fit();
  const aKeys = new Set(a.feasible_candidates.map(candidateKey));
  const bKeys = new Set(b.feasible_candidates.map(candidateKey));
  const gained = b.feasible_candidates.filter((c) => !aKeys.has(candidateKey(c)));
  const lost = a.feasible_candidates.filter((c) => !bKeys.has(candidateKey(c)));
  view.setDelta({ gained, lost });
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
  delta.insertCell().textContent = 'B vs A (drawn on the map)';
  Object.assign(delta.insertCell(), { className: 'gain', textContent: `+${gained.length} gained` });
  Object.assign(delta.insertCell(), { className: 'loss', textContent: `−${lost.length} lost` });
  const changed = Object.keys({ ...pinned.params, ...state.params })
    .filter((k) => pinned.params[k] !== state.params[k])
    .map((k) => `${k}: ${pinned.params[k] ?? 'default'} → ${state.params[k] ?? 'default'}`);
  const note = document.createElement('p');
  note.className = 'muted';
  note.textContent = changed.length ? `parameters changed: ${changed.join(', ')}` : 'same parameters as A';
  $('compare').replaceChildren(table, note);
  buildLegend();
}

function pin(params, result) {
  pinned = { params: { ...params }, result, sample: result ? `${result.scene}|${result.target}|${result.t0}` : '' };
  state.pin = { ...params };
  $('unpin-a').hidden = false;
  writeHash();
}
$('pin-a').addEventListener('click', () => {
  if (!prediction) return;
  pin(state.params, prediction);
  updateCompare(prediction).catch(showError);
});
$('unpin-a').addEventListener('click', () => {
  pinned = null;
  state.pin = null;
  $('unpin-a').hidden = true;
  $('compare').replaceChildren();
  compareView.setScene(null);
  view.setDelta(null);
  buildLegend();
  writeHash();
});

// The methods of the pipeline's Forecaster registry, and which this server runs.
async function loadMethods() {
  const { methods } = await getJson('/api/methods');
  const ul = $('methods');
  ul.replaceChildren();
  for (const m of methods) {
    const li = document.createElement('li');
    li.dataset.method = m.name;
    li.dataset.served = String(m.served);
    li.textContent = `${m.name}${m.served ? ' (runs here)' : ` (not here: ${m.why_not})`}: ${m.doc}`;
    ul.appendChild(li);
  }
}

// Every method the server runs, on the sample in view (POST /api/forecast), drawn on the map
// with a table of its metrics; rerun for each new sample or parameter set while shown.
const METHOD_COLOURS = { prime: '#d62728', cv: '#8c564b', ranker: '#9467bd', regressor: '#e377c2', nn: '#17becf' };
let methodsShown = null;  // the last reply, while the methods are on the map
let methodSerial = 0;
async function runMethods() {
  if (!state.scene || !prediction) return;
  const serial = ++methodSerial;
  $('methods-busy').hidden = false;
  document.body.dataset.methodsBusy = 'true';
  try {
    const reply = await postJson('/api/forecast', { scene: state.scene, target: prediction.target, t0: prediction.t0, params: state.params });
    if (serial !== methodSerial) return;
    showMethods(reply);
  } catch (e) {
    if (serial === methodSerial) showError(e);
  } finally {
    if (serial === methodSerial) { $('methods-busy').hidden = true; document.body.dataset.methodsBusy = 'false'; }
  }
}
function showMethods(reply) {
  methodsShown = reply;
  const drawn = reply.methods.filter((m) => m.trajectories).map((m) => ({ ...m, colour: METHOD_COLOURS[m.name] || '#444' }));
  view.setMethods(drawn);
  const table = document.createElement('table');
  table.innerHTML = '<tr><th>method</th><th>minADE6</th><th>minFDE6</th><th>MR6</th><th>minFDE1</th><th></th></tr>';
  const fmt = (v) => (typeof v === 'number' ? String(+v.toFixed(3)) : '–');
  for (const m of reply.methods) {
    const tr = table.insertRow();
    tr.dataset.method = m.name;
    tr.dataset.trajectories = String(m.trajectories ? m.trajectories.length : 0);
    const name = tr.insertCell();
    const swatch = document.createElement('i');
    swatch.className = 'swatch';
    swatch.style.background = METHOD_COLOURS[m.name] || '#444';
    name.append(swatch, ` ${m.name}`);
    const k6 = m.metrics && m.metrics.k6, k1 = m.metrics && m.metrics.k1;
    for (const v of [k6 && k6.minADE, k6 && k6.minFDE, k6 && k6.MR, k1 && k1.minFDE]) tr.insertCell().textContent = fmt(v);
    tr.insertCell().textContent = m.error ? m.error : m.fell_back_to_cv ? 'no feasible candidate: constant velocity' : (m.metrics && m.metrics.error) || '';
  }
  $('method-results').replaceChildren(table);
  $('method-results').dataset.sample = `${reply.scene}|${reply.sample.target}|${reply.sample.t0}`;
  $('clear-methods').hidden = false;
  buildLegend();
}
$('run-methods').addEventListener('click', () => runMethods());
$('clear-methods').addEventListener('click', () => {
  methodsShown = null;
  ++methodSerial;
  view.setMethods(null);
  $('method-results').replaceChildren();
  delete $('method-results').dataset.sample;
  $('clear-methods').hidden = true;
  buildLegend();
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
    note.textContent = p.scored === false && p.model.loaded ? 'playback frame: the evaluator\'s picks show where they arrive in time'
      : p.metrics && p.metrics.error ? p.metrics.error : p.model.message || 'no metrics for this sample';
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

// The metric over every t0 of the current target (one lean request per step, on demand).
const STRIP_METRICS = {
  oracleFDE: (p) => (p.oracle ? p.oracle.fde : null),
  minFDE6: (p) => (p.metrics && p.metrics.k6 ? p.metrics.k6.minFDE : null),
  minFDE1: (p) => (p.metrics && p.metrics.k1 ? p.metrics.k1.minFDE : null),
  feasible: (p) => p.counts.feasible,
};
let stripSerial = 0;
const STRIP_POINTS = 40;
async function drawStrip() {
  const range = t0Range();
  if (!range || !state.scene) return;
  const serial = ++stripSerial;
  const metric = $('strip-metric').value;
  const values = [];
  const canvas = $('strip');
  $('strip-status').textContent = 'computing…';
  // At most STRIP_POINTS steps (every k-th on a long range), two requests in flight (the
  // server's workers), without per-step states.
  const stride = Math.max(1, Math.ceil((range.max - range.min + 1) / STRIP_POINTS));
  const steps = [];
  for (let t0 = range.min; t0 <= range.max; t0 += stride) steps.push(t0);
  const worker = async () => {
    while (steps.length && serial === stripSerial) {
      const t0 = steps.shift();
      try {
        const p = await predict({ ...requestBody(t0), states: 'none' });
        values.push({ t0, value: STRIP_METRICS[metric](p) });
      } catch { values.push({ t0, value: null }); }
      if (serial === stripSerial) paintStrip(canvas, values, range, stride);
    }
  };
  await Promise.all([worker(), worker()]);
  if (serial !== stripSerial) return;
  canvas.dataset.points = String(values.filter((v) => v.value !== null).length);
  $('strip-status').textContent = `${metric} over t0 ${range.min}..${range.max} of ${state.target} (click to go there)`;
}
function paintStrip(canvas, values, range, stride) {
  const ctx = canvas.getContext('2d');
  const W = canvas.width = canvas.clientWidth * (window.devicePixelRatio || 1);
  const H = canvas.height = canvas.clientHeight * (window.devicePixelRatio || 1);
  ctx.clearRect(0, 0, W, H);
  const finite = values.filter((v) => Number.isFinite(v.value));
  const hi = Math.max(1e-9, ...finite.map((v) => v.value));
  const x = (t0) => ((t0 - range.min + 0.5) / (range.max - range.min + 1)) * W;
  ctx.fillStyle = '#2f6fde';
  const bar = Math.max(2, (W * stride) / (range.max - range.min + 1) - 2);
  for (const v of finite) {
    const h = (v.value / hi) * (H - 4);
    ctx.fillRect(x(v.t0) - bar / 2, H - h, bar, h);
  }
  if (state.t0 !== null) { ctx.fillStyle = '#d62728'; ctx.fillRect(x(state.t0) - 1, 0, 2, H); }
  canvas.onclick = (e) => {
    const r = canvas.getBoundingClientRect();
    const t0 = range.min + Math.floor(((e.clientX - r.left) / r.width) * (range.max - range.min + 1));
    stopPlaying();
    setT0(t0);
  };
}
$('strip-run').addEventListener('click', () => drawStrip().catch(showError));

function showInspector(selection) {
  const c = view.candidate(selection);
  const box = $('inspector');
  box.replaceChildren();
  $('inspector-empty').hidden = !!c;
  if (!c) return;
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
    // What its probability was made of (p ~ mass^a spread^-b, predict.mass_power / spread_power).
    const mode = rank >= 0 ? prediction.prediction.trajectories[rank] : null;
    if (mode && mode.mass !== undefined) {
      rows.push(['probability', mode.probability.toFixed(3)]);
      rows.push(['covered mass', mode.mass.toFixed(3)]);
      rows.push(['spread', `${mode.spread_m.toFixed(2)} m`]);
    }
  } else if (selection.kind === 'feasible') {
    rows.push(['score', prediction.scored === false && prediction.model.loaded ? 'not scored (playback frame)' : 'no model loaded']);
  }
  box.appendChild(kvTable(rows));
  box.dataset.identity = identityText(c);
  if (!c.states || !c.states.t) return;  // a playback frame carries positions only
  const L = prediction.limits;
  const reject = c.feasible ? -1 : c.reject_step;
  const arr = (a) => Array.from(a);
  box.appendChild(linePlot({ title: 'speed', unit: 'm/s', t: arr(c.states.t), series: arr(c.states.v), limits: [L.max_speed], rejectIndex: reject }));
  box.appendChild(linePlot({ title: 'acceleration', unit: 'm/s²', t: arr(c.states.t), series: arr(c.states.a), limits: [L.max_accel, -L.max_accel], rejectIndex: reject }));
  box.appendChild(linePlot({ title: 'curvature', unit: '1/m', t: arr(c.states.t), series: arr(c.states.kappa), limits: [L.max_curvature, -L.max_curvature], rejectIndex: reject }));
}

// ---------- tabs ----------
function selectTab(name) {
  state.tab = TABS.includes(name) ? name : 'constraints';
  for (const b of document.querySelectorAll('.tabs button')) b.setAttribute('aria-selected', String(b.dataset.tab === state.tab));
  for (const s of document.querySelectorAll('.tab')) s.hidden = s.id !== `tab-${state.tab}`;
  // The comparison view can only size itself once its tab is shown.
  if (state.tab === 'compare' && pinned && prediction) updateCompare(prediction).catch(showError);
  writeHash();
}
for (const b of document.querySelectorAll('.tabs button')) b.addEventListener('click', () => selectTab(b.dataset.tab));

// ---------- constraints ----------
let paramTimer = null;
function onParamChange(name, value) {
  if (value === undefined) delete state.params[name]; else state.params[name] = value;
  writeHash();
  clearTimeout(paramTimer);
  if (!sceneDoc) return;
  stopPlaying();
  // The sample tunables move the t0 range (one more request): those wait for the slider to rest.
  if (!name.startsWith(SAMPLE_GROUP)) { runPredict(); return; }
  paramTimer = setTimeout(async () => {
    try {
      await refreshSampling();
      state.t0 = clampT0(state.t0);
      fillTargets();
      if (!showSampleHint()) runPredict();
    } catch (e) { showError(e); }
  }, 150);
}
$('reset-params').addEventListener('click', () => {
  state.params = {};
  paramsPanel.setValues({});
  onParamChange(SAMPLE_GROUP, undefined);
});

// ---------- failures ----------
$('failure-form').addEventListener('submit', async (e) => {
  e.preventDefault();
  const request = { metric: $('failure-metric').value, threshold: Number($('failure-threshold').value), params: { ...state.params } };
  try {
    const started = await (await fetch('/api/failures', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(request) })).json();
    if (started.error) throw new ApiError(400, started.error, started.field);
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
  lastFailures = job;
  const ol = $('failure-list');
  ol.replaceChildren();
  if (job.summary) {
    $('failure-progress').textContent = `${job.summary.above_threshold} of ${job.summary.samples} samples with ${job.metric} ≥ ${job.threshold} (mean ${+job.summary.mean.toFixed(3)})`;
  }
  $('failure-export').hidden = !(job.worst && job.worst.length);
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
      state.selection = null;
      await openScene(row.scene, true);
    });
    li.appendChild(b);
    ol.appendChild(li);
  }
}

// The failure list as a file: the rows shown, with the job's metric, threshold and tunables.
function failureRows() {
  return (lastFailures.worst || []).map((r) => ({ scene: r.scene, target: r.target, t0: r.t0, metric: lastFailures.metric, value: r.value }));
}
function download(name, type, text) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(new Blob([text], { type }));
  a.download = name;
  document.body.appendChild(a);
  a.click();
  setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 0);
}
$('failure-csv').addEventListener('click', () => {
  const rows = failureRows();
  const quote = (v) => (/[",\n]/.test(String(v)) ? `"${String(v).replace(/"/g, '""')}"` : String(v));
  const text = ['scene,target,t0,metric,value', ...rows.map((r) => [r.scene, r.target, r.t0, r.metric, r.value].map(quote).join(','))].join('\n') + '\n';
  download(`failures_${lastFailures.metric}.csv`, 'text/csv', text);
});
$('failure-json').addEventListener('click', () => {
  const doc = { metric: lastFailures.metric, threshold: lastFailures.threshold, params: lastFailures.params || {}, summary: lastFailures.summary, rows: failureRows() };
  download(`failures_${lastFailures.metric}.json`, 'application/json', JSON.stringify(doc, null, 1) + '\n');
});

$('copy-link').addEventListener('click', async () => {
  try { await navigator.clipboard.writeText(location.href); } catch { showError(new Error(`copy this link: ${location.href}`)); }
});

window.addEventListener('hashchange', async () => {
  const before = JSON.stringify({ s: state.scene, t: state.target, t0: state.t0, p: state.params });
  readHash();
  const note = checkParams(state.params, 'tunables');
  if (note) showNote(note);
  if (paramsPanel) paramsPanel.setValues(state.params);
  buildLayerToggles();
  view.setLayers(state.layers, state.hiddenReasons);
  selectTab(state.tab);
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
  // Everything the first drawing needs is asked for at once; the scene list (whose first
  // page may load scenes on the server) only holds up a landing view without a scene.
  const listed = loadSceneList();
  const health = getJson('/api/health').catch((e) => { showError(e); return null; });
  try {
    const catalog = await getJson('/api/params');
    specs = catalog.params;
    const notes = [checkParams(state.params, 'tunables'), state.pin ? checkParams(state.pin, 'compare pin') : ''].filter(Boolean);
    if (notes.length) showNote(notes.join(' '));
    paramsPanel = new ParamsPanel($('params'), specs, catalog.groups, onParamChange);
    paramsPanel.setValues(state.params);
  } catch (e) { showError(e); }
  selectTab(state.tab);
  const restoredView = state.view;
  // A landing view: without a scene in the link, the first scene of the list is drawn.
  if (state.scene) await openScene(state.scene, true);
  else {
    const list = await listed;
    if (list && list.scenes.length) await openScene(list.scenes[0].id);
  }
  if (restoredView) { state.view = restoredView; view.setView(restoredView); }
  if (state.pin && prediction) {
    try {
      pin(state.pin, null);
      await updateCompare(prediction);
    } catch (e) { showError(e); }
  }
  const h = await health;
  if (h && !prediction) {
    const badge = $('model-status');
    badge.textContent = h.model.loaded ? `model: ${h.model.path}` : 'no model: candidates only';
    badge.classList.toggle('ok', h.model.loaded);
    badge.title = h.model.message || '';
  }
  loadMethods().catch(showError);
  await listed;
  for (const b of document.querySelectorAll('#scene-list button')) b.classList.toggle('active', b.dataset.scene === state.scene);
  writeHash();
  document.body.dataset.ready = 'true';
}
start();
