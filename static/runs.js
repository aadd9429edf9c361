// The runs tab: finished evaluation runs the server loaded (`prime serve --runs PATH`),
// browsed without re-running them. A run's metadata, its headline table (per source,
// recording, dataset or initial-speed band), one histogram per method, and a sortable,
// filterable table of every sample, virtualised (only the rows on screen exist; pages of
// rows come from /api/runs/{id}/samples as they scroll in). A row opens its sample in the
// interactive view (through the URL hash, as a link would) and shows, beside it, that run's
// predictions drawn with the live re-run's. Two runs side by side give the regression view:
// the samples that got worse and better.
import { getJson, postJson } from './api.js';

const $ = (id) => document.getElementById(id);
const ROW_HEIGHT = 22;
const PAGE = 200;  // rows per request
// The summary's groupings (pipeline/scoring.cpp): real / synthetic, every recording source,
// the sources pooled by dataset, and the target's initial-speed bands in speed order.
const HEADLINE_GROUPS = [
  ['source', (s) => Object.entries(s.by_source || {}), 'source (real / synthetic)'],
  ['recording', (s) => Object.entries(s.by_dataset || {}), 'recording'],
  ['dataset', (s) => Object.entries(s.by_family || {}), 'dataset (its recordings pooled)'],
  ['speed', (s) => Object.entries(s.by_speed || {}).sort((a, b) => parseFloat(a[0]) - parseFloat(b[0])), 'initial speed'],
];
const METHOD_COLOURS = ['#d62728', '#1f77b4', '#ff7f0e', '#9467bd', '#8c564b', '#17becf'];
const IMPORTED_COLOUR = '#c2185b';  // imported predictions: their own colour everywhere
const LIVE_COLOUR = '#2f6fde';
const TRUTH_COLOUR = '#2ca02c';
const COLUMNS = [
  { key: 'minFDE6', label: 'minFDE6' }, { key: 'minADE6', label: 'minADE6' }, { key: 'MR6', label: 'MR6' },
  { key: 'minFDE1', label: 'minFDE1' }, { key: 'p_minFDE6', label: 'p-minFDE6' }, { key: 'brier_minFDE6', label: 'brier' },
];

const runs = { list: [], byId: new Map(), current: null, detail: null, compareWith: '' };
const table = { method: null, sort: 'minFDE6', order: 'desc', total: 0, pages: new Map(), serial: 0, pending: new Set() };
let models = null;
let liveResult = null;     // the interactive view's latest prediction (app.js sends it)
let opened = null;         // { run, row, record, runPrediction, forecast }

const fmt = (v) => (v === null || v === undefined ? '–' : typeof v === 'boolean' ? (v ? 'yes' : 'no') : Number.isFinite(v) ? (+v.toFixed(3)).toString() : String(v));
const el = (tag, attrs = {}, text = '') => {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v; else if (k in e && k !== 'list') e[k] = v; else e.setAttribute(k, v);
  }
  if (text) e.textContent = text;
  return e;
};
function methodColour(run, method) {
  if (run && run.imported) return IMPORTED_COLOUR;
  const i = run ? run.methods.indexOf(method) : 0;
  return METHOD_COLOURS[Math.max(0, i) % METHOD_COLOURS.length];
}
function showError(e) {
  const box = $('error');
  if (!box) return;
  $('error-text').textContent = `${e.status ? `${e.status}: ` : ''}${e.message}${e.field ? ` (field: ${e.field})` : ''}`;
  box.hidden = false;
}

// ---------- the settings the loaded models cover (GET /api/models) ----------
function showModels() {
  const span = $('model-settings');
  if (!span || !models) return;
  const loaded = models.models.filter((m) => m.loaded);
  const covered = models.settings.filter((s) => s.covered_by.length).map((s) => s.name);
  const missing = models.settings.filter((s) => !s.covered_by.length).map((s) => s.name);
  span.textContent = loaded.length ? `covers: ${covered.join(', ') || 'no preset'}` : 'no model';
  span.title = [
    ...loaded.map((m) => `${m.method} ${m.path}: ${m.setting.describe}`),
    `requested: ${models.requested.describe}`,
    missing.length ? `no model loaded for: ${missing.join(', ')}` : '',
  ].filter(Boolean).join('\n');
  span.dataset.covers = covered.join(',');
}

// ---------- panel ----------
function buildPanel() {
  const panel = $('runs-panel');
  panel.replaceChildren();
  const head = el('div', { class: 'runs-head' });
  const runSelect = el('select', { id: 'runs-run', 'aria-label': 'run' });
  for (const r of runs.list) runSelect.append(el('option', { value: r.id }, `${r.id} (${r.samples} samples)`));
  const compareSelect = el('select', { id: 'runs-compare', 'aria-label': 'compare with run' });
  compareSelect.append(el('option', { value: '' }, '— no comparison —'));
  for (const r of runs.list) compareSelect.append(el('option', { value: r.id }, `vs ${r.id}`));
  const close = el('button', { type: 'button', id: 'runs-close', 'aria-label': 'close runs' }, '×');
  head.append(el('b', {}, 'Run '), runSelect, compareSelect, el('span', { class: 'spacer' }), close);
  const meta = el('div', { id: 'runs-meta', class: 'runs-meta' });
  const body = el('div', { class: 'runs-body' });
  const left = el('div', { class: 'runs-left' });
  const groupSelect = el('select', { id: 'runs-group', 'aria-label': 'headline per' });
  for (const [v, , label] of HEADLINE_GROUPS) groupSelect.append(el('option', { value: v }, label));
  groupSelect.addEventListener('change', showHeadline);
  const headlineTitle = el('h3', {}, 'Headline per ');
  headlineTitle.append(groupSelect);
  left.append(headlineTitle, el('div', { id: 'runs-headline' }),
    el('h3', {}, 'Histograms'), el('div', { id: 'runs-histograms' }),
    el('div', { id: 'runs-regression' }));
  const right = el('div', { class: 'runs-right' });
  const filters = el('form', { id: 'runs-filters', class: 'runs-filters' });
  filters.addEventListener('submit', (e) => e.preventDefault());
  const select = (id, label, options) => {
    const s = el('select', { id, 'aria-label': label });
    for (const [v, t] of options) s.append(el('option', { value: v }, t));
    filters.append(el('label', {}, `${label} `), s);
    return s;
  };
  select('runs-method', 'method', []);
  select('runs-source', 'source', [['', 'any'], ['real', 'real'], ['synthetic', 'synthetic']]);
  select('runs-missed', 'missed', [['', 'any'], ['yes', 'yes'], ['no', 'no']]);
  select('runs-oracle', 'oracle missed', [['', 'any'], ['yes', 'yes'], ['no', 'no']]);
  select('runs-fallback', 'fallback', [['', 'any'], ['yes', 'yes'], ['no', 'no']]);
  select('runs-worse', 'worse than', [['', '—']]);
  const margin = el('input', { id: 'runs-margin', type: 'number', value: '0', min: '0', step: '0.5', 'aria-label': 'margin (m)' });
  filters.append(el('label', {}, 'by '), margin, el('span', {}, ' m'));
  const text = el('input', { id: 'runs-text', type: 'search', placeholder: 'scene or target', 'aria-label': 'scene text' });
  filters.append(text);
  const count = el('div', { id: 'runs-count', class: 'muted' });
  const header = el('div', { id: 'runs-header', class: 'runs-row runs-header' });
  const scroller = el('div', { id: 'runs-scroller', class: 'runs-scroller', tabindex: '0' });
  const spacer = el('div', { id: 'runs-spacer', class: 'runs-spacer' });
  scroller.append(spacer);
  right.append(filters, count, header, scroller);
  body.append(right, left);
  panel.append(head, meta, body);

  runSelect.addEventListener('change', () => selectRun(runSelect.value));
  compareSelect.addEventListener('change', () => { runs.compareWith = compareSelect.value; showRegression(); });
  close.addEventListener('click', () => setPanelOpen(false));
  for (const id of ['runs-method', 'runs-source', 'runs-missed', 'runs-oracle', 'runs-fallback', 'runs-worse'])
    $(id).addEventListener('change', () => { if (id === 'runs-method') table.method = $(id).value; reloadTable(); });
  let timer = null;
  for (const input of [margin, text]) input.addEventListener('input', () => { clearTimeout(timer); timer = setTimeout(reloadTable, 200); });
  let frame = 0;
  scroller.addEventListener('scroll', () => { if (!frame) frame = requestAnimationFrame(() => { frame = 0; renderRows(); }); });
  new ResizeObserver(() => renderRows()).observe(scroller);
}

function setPanelOpen(open) {
  $('runs-panel').hidden = !open;
  $('runs-tab').setAttribute('aria-selected', String(open));
  if (open) renderRows();
}

async function selectRun(id) {
  const run = runs.byId.get(id);
  runs.current = run;
  runs.detail = await getJson(`/api/runs/${encodeURIComponent(id)}`);
  table.method = run.methods.includes('prime') ? 'prime' : run.methods[0];
  const methodSelect = $('runs-method');
  methodSelect.replaceChildren(...run.methods.map((m) => el('option', { value: m }, m)));
  methodSelect.value = table.method;
  $('runs-worse').replaceChildren(el('option', { value: '' }, '—'), ...run.methods.map((m) => el('option', { value: m }, m)));
  showMeta();
  showHeadline();
  buildHeader();
  await reloadTable();
  showRegression();
}

function showMeta() {
  const r = runs.detail;
  const changed = Object.entries(r.params).map(([k, v]) => `${k}=${v}`).join(', ');
  const setting = r.setting ? `${r.setting.history_s} s + ${r.setting.future_s} s` : 'not recorded';
  const parts = [
    ['source', `${r.source}${r.files.length > 1 ? ` (${r.files.length} files)` : ''}`], ['data', r.data ?? 'not recorded'],
    ['model', r.model ?? (r.imported ? 'imported predictions' : 'not recorded')], ['methods', r.methods.join(', ')],
    ['setting', setting], ['tunables', changed || (r.tunables && Object.keys(r.tunables).length ? 'defaults' : 'not recorded')],
    ['date', r.date], ['samples', `${r.samples} scored${r.unscored ? `, ${r.unscored} not (${r.failed} failed)` : ''}`],
  ];
  const meta = $('runs-meta');
  meta.replaceChildren();
  for (const [k, v] of parts) meta.append(el('span', {}, `${k}: `), el('b', { 'data-meta': k }, v), ' ');
  if (r.served_model === false) meta.append(el('span', { class: 'runs-warn' }, 'the server runs another model: re-runs of this run\'s samples use it'));
  if (r.note) meta.append(el('span', { class: 'muted' }, r.note));
}

function showHeadline() {
  const s = runs.detail.summary;
  const choice = $('runs-group').value;
  const [, groupsOf] = HEADLINE_GROUPS.find(([v]) => v === choice) || HEADLINE_GROUPS[0];
  const groups = [['all', s], ...groupsOf(s)];
  const cols = ['minADE6', 'minFDE6', 'MR6', 'p_minFDE6', 'brier_minFDE6', 'MR1', 'minFDE1', 'infeasible'];
  // Per speed band, the share of the model's training samples in it (where the run knows
  // them): a band the model hardly saw explains its misses there (pipeline/training_domain.h).
  const domain = runs.detail.training_domain || {};
  const training = new Map((choice === 'speed' ? domain.bands || [] : []).map((b) => [b.band, b]));
  const t = el('table', { class: 'runs-headline' });
  t.dataset.group = choice;
  const h = t.insertRow();
  // The training share next to n, where it is seen without scrolling the metrics.
  for (const c of [choice, 'n', ...(choice === 'speed' ? ['training share'] : []), 'method', ...cols]) h.append(el('th', {}, c));
  for (const [name, g] of groups) {
    for (const m of runs.current.methods) {
      const tr = t.insertRow();
      tr.dataset.group = name;
      tr.dataset.method = m;
      tr.insertCell().textContent = name;
      tr.insertCell().textContent = g.samples;
      if (choice === 'speed') {
        const b = name === 'all' && domain.bands ? { training_share: 1, training_samples: domain.training_samples } : training.get(name);
        const cell = tr.insertCell();
        cell.className = 'num';
        cell.dataset.training = b ? b.training_samples : '';
        cell.textContent = b ? `${(100 * b.training_share).toFixed(1)} % (${b.training_samples})${b.under_represented ? ' (!)' : ''}` : '?';
      }
      const mc = tr.insertCell();
      mc.append(el('span', { class: 'swatch', style: `background:${methodColour(runs.current, m)}` }), m);
      for (const c of cols) {
        const v = g.methods[m][c];
        Object.assign(tr.insertCell(), { className: 'num', textContent: c === 'infeasible' ? `${(100 * v).toFixed(2)} %` : fmt(v) });
      }
    }
  }
  const note = choice !== 'speed' ? ''
    : domain.warning || (domain.unknown ? `the model's training samples per band: unknown (${domain.unknown})` : '');
  $('runs-headline').replaceChildren(t, ...(note ? [el('p', { class: domain.warning ? 'runs-warn' : 'muted', id: 'runs-domain-note' }, note)] : []));
}

async function showHistograms() {
  const box = $('runs-histograms');
  const q = filterQuery();
  q.delete('method');
  q.set('metric', table.sort === 'index' || table.sort === 'oracle_fde' ? 'minFDE6' : table.sort);
  q.set('bins', 30);
  const h = await getJson(`/api/runs/${encodeURIComponent(runs.current.id)}/histogram?${q}`);
  box.replaceChildren();
  for (const [m, stats] of Object.entries(h.methods)) {
    const canvas = el('canvas', { width: 300, height: 70, class: 'runs-hist', 'aria-label': `histogram of ${h.metric} for ${m}` });
    canvas.dataset.method = m;
    const ctx = canvas.getContext('2d');
    const max = Math.max(1, ...stats.counts);
    const w = canvas.width / stats.counts.length;
    ctx.fillStyle = methodColour(runs.current, m);
    stats.counts.forEach((c, i) => { const bh = (c / max) * (canvas.height - 14); ctx.fillRect(i * w + 0.5, canvas.height - 12 - bh, w - 1, bh); });
    ctx.fillStyle = '#555';
    ctx.font = '10px sans-serif';
    ctx.fillText(fmt(h.min), 1, canvas.height - 2);
    const right = fmt(h.max);
    ctx.fillText(right, canvas.width - ctx.measureText(right).width - 1, canvas.height - 2);
    const caption = el('div', { class: 'muted' }, `${m}: ${h.metric} mean ${fmt(stats.mean)}, median ${fmt(stats.median)} (${stats.counted} samples)`);
    box.append(caption, canvas);
  }
}

// ---------- the table ----------
function filterQuery() {
  const q = new URLSearchParams();
  q.set('method', table.method);
  const add = (name, id) => { const v = $(id).value; if (v) q.set(name, v); };
  add('source', 'runs-source');
  add('missed', 'runs-missed');
  add('oracle_missed', 'runs-oracle');
  add('fallback', 'runs-fallback');
  add('worse_than', 'runs-worse');
  if ($('runs-worse').value && Number($('runs-margin').value) > 0) q.set('margin', $('runs-margin').value);
  const text = $('runs-text').value.trim();
  if (text) q.set('filter', text);
  return q;
}

function columns() {
  const others = runs.current.methods.filter((m) => m !== table.method);
  return [
    { key: 'index', label: '#', get: (r) => r.index },
    { key: 'scene', label: 'scene', get: (r) => r.scene, wide: true },
    { key: null, label: 'target', get: (r) => r.target },
    { key: null, label: 't0', get: (r) => r.t0 },
    { key: null, label: 'source', get: (r) => r.source },
    ...COLUMNS.map((c) => ({ key: c.key, label: c.label, get: (r) => r.metrics[table.method][c.key], num: true })),
    { key: 'oracle_fde', label: 'oracle FDE', get: (r) => r.oracle_fde, num: true },
    { key: null, label: 'fallback', get: (r) => r.metrics[table.method].fallback },
    ...others.map((m) => ({ key: null, label: `${m} minFDE6`, get: (r) => r.metrics[m].minFDE6, num: true })),
  ];
}

function gridTemplate(cols) { return cols.map((c) => (c.wide ? 'minmax(140px, 2fr)' : 'minmax(54px, 1fr)')).join(' '); }

function buildHeader() {
  const header = $('runs-header');
  header.replaceChildren();
  const cols = columns();
  header.style.gridTemplateColumns = gridTemplate(cols);
  for (const c of cols) {
    const b = el('button', { type: 'button', class: c.num ? 'num' : '' }, c.label + (table.sort === c.key ? (table.order === 'desc' ? ' ▼' : ' ▲') : ''));
    if (c.key) {
      b.dataset.sort = c.key;
      b.addEventListener('click', () => {
        if (table.sort === c.key) table.order = table.order === 'desc' ? 'asc' : 'desc';
        else { table.sort = c.key; table.order = c.key === 'index' || c.key === 'scene' ? 'asc' : 'desc'; }
        buildHeader();
        reloadTable();
      });
    } else b.disabled = true;
    header.append(b);
  }
}

async function reloadTable() {
  table.pages = new Map();
  table.pending = new Set();
  const serial = ++table.serial;
  buildHeader();
  await loadPage(0, serial);
  if (serial !== table.serial) return;
  $('runs-scroller').scrollTop = 0;
  renderRows();
  showHistograms().catch(showError);
}

async function loadPage(page, serial = table.serial) {
  if (table.pages.has(page) || table.pending.has(page)) return;
  table.pending.add(page);
  try {
    const q = filterQuery();
    q.set('sort', table.sort);
    q.set('order', table.order);
    q.set('offset', page * PAGE);
    q.set('limit', PAGE);
    const answer = await getJson(`/api/runs/${encodeURIComponent(runs.current.id)}/samples?${q}`);
    if (serial !== table.serial) return;
    table.total = answer.total;
    table.pages.set(page, answer.rows);
    $('runs-count').textContent = `${answer.total} of ${runs.current.samples} samples match, sorted by ${table.method} ${table.sort} ${table.order}`;
    renderRows();
  } catch (e) { showError(e); } finally { table.pending.delete(page); }
}

function rowAt(i) {
  const page = table.pages.get(Math.floor(i / PAGE));
  return page ? page[i % PAGE] : null;
}

// Only the rows in view (and a few beyond) exist; the spacer gives the scroll bar its length.
function renderRows() {
  const scroller = $('runs-scroller');
  if (!scroller || !runs.current || $('runs-panel').hidden) return;
  const spacer = $('runs-spacer');
  spacer.style.height = `${table.total * ROW_HEIGHT}px`;
  const first = Math.max(0, Math.floor(scroller.scrollTop / ROW_HEIGHT) - 5);
  const last = Math.min(table.total, Math.ceil((scroller.scrollTop + scroller.clientHeight) / ROW_HEIGHT) + 5);
  const cols = columns();
  const template = gridTemplate(cols);
  const keep = new Map();
  for (const node of [...spacer.children]) {
    const i = Number(node.dataset.row);
    if (i < first || i >= last || node.dataset.filled !== 'true') node.remove(); else keep.set(i, node);
  }
  // The next page before it scrolls in, in either direction.
  for (const i of [last + PAGE / 2, first - PAGE / 2]) if (i >= 0 && i < table.total && !rowAt(i)) loadPage(Math.floor(i / PAGE));
  for (let i = first; i < last; ++i) {
    if (keep.has(i)) continue;
    const row = rowAt(i);
    if (!row) { loadPage(Math.floor(i / PAGE)); }
    const div = el('div', { class: 'runs-row', role: 'row' });
    div.dataset.row = i;
    div.style.transform = `translateY(${i * ROW_HEIGHT}px)`;
    div.style.gridTemplateColumns = template;
    if (row) {
      div.dataset.filled = 'true';
      div.dataset.scene = row.scene;
      div.dataset.target = row.target;
      div.dataset.t0 = row.t0;
      if (row.metrics[table.method].MR6) div.classList.add('missed');
      for (const c of cols) {
        const v = c.get(row);
        div.append(el('span', { class: c.num ? 'num' : '', title: String(v ?? '') }, c.key === 'scene' ? String(v) : fmt(v)));
      }
      div.addEventListener('click', () => openSample(runs.current, row));
    } else {
      div.append(el('span', { class: 'muted' }, '…'));
    }
    spacer.append(div);
  }
}

// ---------- regression view: run A (selected) against run B ----------
async function showRegression() {
  const box = $('runs-regression');
  box.replaceChildren();
  const b = runs.byId.get(runs.compareWith);
  if (!b || !runs.current) return;
  const a = runs.current;
  const methodB = b.methods.includes(table.method) ? table.method : b.methods[0];
  const q = new URLSearchParams({ method: table.method, method_b: methodB, metric: 'minFDE6', margin: '0.1', limit: '100' });
  try {
    const [worse, better] = await Promise.all(['worse', 'better'].map((show) => {
      q.set('show', show);
      return getJson(`/api/runs/${encodeURIComponent(a.id)}/compare/${encodeURIComponent(b.id)}?${q}`);
    }));
    box.append(el('h3', {}, `Regression: ${a.id} (${table.method}) → ${b.id} (${methodB}), minFDE6, margin 0.1 m`));
    box.append(el('p', { id: 'runs-regression-counts' },
      `${worse.common} samples in both: ${worse.worse} worse, ${worse.better} better, ${worse.same} within the margin; ` +
      `${worse.only_a} only in ${a.id}, ${worse.only_b} only in ${b.id}`));
    for (const [title, answer, cls] of [['worse', worse, 'loss'], ['better', better, 'gain']]) {
      const list = el('ol', { class: `runs-reg ${cls}` });
      for (const r of answer.rows) {
        const li = el('li');
        const button = el('button', { type: 'button' }, `${fmt(r.a)} → ${fmt(r.b)} (${r.delta > 0 ? '+' : ''}${fmt(r.delta)})  ${r.scene.slice(0, 10)} ${r.target} @${r.t0}`);
        button.addEventListener('click', () => openSample(a, r));
        li.append(button);
        list.append(li);
      }
      box.append(el('h4', {}, `${title} (${answer.total}, top ${answer.rows.length})`), list);
    }
  } catch (e) { showError(e); }
}

// ---------- one sample: the run's predictions beside the live re-run ----------
async function openSample(run, row) {
  const started = performance.now();
  // The interactive view opens it as a link would: scene, target, t0 in the hash, the current
  // sliders kept; the run's observed/predicted horizon too, so the window exists.
  const h = new URLSearchParams(location.hash.slice(1));
  for (const k of ['scene', 'target', 't0', 'view']) h.delete(k);
  h.set('scene', row.scene);
  h.set('target', row.target);
  h.set('t0', row.t0);
  const params = runs.byId.get(run.id).params || {};
  for (const k of ['sample.history_s', 'sample.future_s']) if (k in params) h.set(`p.${k}`, params[k]);
  opened = { run, row, started, record: null, runPrediction: null, forecast: null, runParams: {}, remaking: false };
  setPanelOpen(false);
  $('run-sample').hidden = false;
  $('run-sample-title').textContent = `${run.id}: ${row.scene.slice(0, 12)}… ${row.target} @${row.t0}`;
  document.body.dataset.runSample = `${row.scene}|${row.target}|${row.t0}`;
  location.hash = h.toString();
  const mine = opened;
  try {
    const q = new URLSearchParams({ scene: row.scene, target: row.target, t0: row.t0 });
    const detail = await getJson(`/api/runs/${encodeURIComponent(run.id)}/sample?${q}`);
    if (mine !== opened) return;
    opened.record = detail.record;
    opened.forecast = detail.forecast;
    opened.runParams = detail.params;
    drawRunSample();
    // An eval run keeps metrics, not trajectories: its predictions are made again with the
    // run's tunables (deterministic; "reproduced" says whether they give the file's numbers).
    // When the live re-run has those tunables it is that prediction; otherwise it is asked for
    // once the view has its own, so the two do not compete for the workers.
    if (!detail.forecast) setTimeout(() => remakeRunPrediction(mine), 3000);
    remakeRunPrediction(mine, false);
  } catch (e) { showError(e); }
}

const sameParams = (a, b) => {
  const ka = Object.keys(a || {}), kb = Object.keys(b || {});
  return ka.length === kb.length && ka.every((k) => Number(a[k]) === Number(b[k]));
};

async function remakeRunPrediction(mine, force = true) {
  if (!mine || mine !== opened || !opened.record || opened.forecast || opened.runPrediction || opened.remaking) return;
  const { record } = opened;
  const live = liveResult && liveResult.scene === record.scene && liveResult.target === record.target && liveResult.t0 === record.t0 ? liveResult : null;
  if (live && sameParams(live.params, opened.runParams)) {
    opened.runPrediction = live;
    drawRunSample();
    return;
  }
  if (!live && !force) return;  // wait for the view's own prediction first
  opened.remaking = true;
  try {
    const made = await postJson('/api/predict', { scene: record.scene, target: record.target, t0: record.t0, params: opened.runParams, states: 'none' });
    if (mine !== opened) return;
    opened.runPrediction = made;
    drawRunSample();
  } catch (e) { showError(e); }
}

function drawRunSample() {
  if (!opened || !opened.record) return;
  const { run, record } = opened;
  const canvas = $('run-sample-canvas');
  const ctx = canvas.getContext('2d');
  const sets = [];  // { label, colour, dash, width, trajectories: [[x[], y[]]] }, drawn in this order
  const rowsOf = (p) => (p && p.prediction ? p.prediction.trajectories.map((t) => [t.x, t.y]) : []);
  const live = liveResult && liveResult.scene === record.scene && liveResult.target === record.target && liveResult.t0 === record.t0 ? liveResult : null;
  // The live re-run under the run's: where both agree the run's dashes show on top of it.
  if (live) sets.push({ label: 'live re-run (current sliders)', colour: LIVE_COLOUR, dash: [], width: 4, trajectories: rowsOf(live) });
  if (opened.forecast) sets.push({ label: `${opened.forecast.method} (imported)`, colour: IMPORTED_COLOUR, dash: [5, 3], width: 2, trajectories: opened.forecast.trajectories.map((t) => [t.x, t.y]) });
  else if (opened.runPrediction) sets.push({ label: `${run.id}: prime re-made with the run's tunables`, colour: methodColour(run, 'prime'), dash: [5, 3], width: 2, trajectories: rowsOf(opened.runPrediction) });
  const truthSource = live || opened.runPrediction;
  const truth = truthSource && truthSource.ground_truth ? [truthSource.ground_truth.x, truthSource.ground_truth.y] : null;
  const all = [...sets.flatMap((s) => s.trajectories), ...(truth ? [truth] : [])];
  const xs = all.flatMap((t) => t[0]), ys = all.flatMap((t) => t[1]);
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  if (xs.length) {
    const minX = Math.min(...xs), maxX = Math.max(...xs), minY = Math.min(...ys), maxY = Math.max(...ys);
    const span = Math.max(maxX - minX, maxY - minY, 5) * 1.1;
    const cx = (minX + maxX) / 2, cy = (minY + maxY) / 2, s = canvas.width / span;
    const px = (x) => canvas.width / 2 + (x - cx) * s, py = (y) => canvas.height / 2 - (y - cy) * s;
    const line = (t, colour, width, dash) => {
      ctx.strokeStyle = colour; ctx.lineWidth = width; ctx.setLineDash(dash);
      ctx.beginPath();
      t[0].forEach((x, i) => (i ? ctx.lineTo(px(x), py(t[1][i])) : ctx.moveTo(px(x), py(t[1][i]))));
      ctx.stroke();
    };
    for (const set of sets) for (const t of set.trajectories) line(t, set.colour, set.width, set.dash);
    if (truth) {
      line(truth, TRUTH_COLOUR, 3, []);
      const n = truth[0].length - 1;
      ctx.fillStyle = TRUTH_COLOUR;
      ctx.beginPath(); ctx.arc(px(truth[0][n]), py(truth[1][n]), 5, 0, 2 * Math.PI); ctx.fill();
    }
  }
  const legend = $('run-sample-legend');
  legend.replaceChildren(...sets.map((s) => el('div', {}, '')).map((d, i) => {
    d.append(el('i', { style: `background:${sets[i].colour}` }), sets[i].label);
    return d;
  }));
  if (truth) { const d = el('div'); d.append(el('i', { style: `background:${TRUTH_COLOUR}` }), 'ground truth'); legend.append(d); }
  // The run's numbers from its file beside the live re-run's.
  const t = el('table', { id: 'run-sample-metrics' });
  t.innerHTML = '<tr><th></th><th>minFDE6</th><th>minADE6</th><th>MR6</th></tr>';
  for (const m of run.methods) {
    const r = record.methods[m];
    const tr = t.insertRow();
    tr.dataset.method = m;
    tr.insertCell().textContent = m === run.id ? m : `${run.id} ${m}`;
    for (const k of ['minFDE6', 'minADE6', 'MR6']) Object.assign(tr.insertCell(), { className: 'num', textContent: fmt(r[k]) });
  }
  const remade = opened.runPrediction && opened.runPrediction.metrics && opened.runPrediction.metrics.k6;
  if (remade && run.methods.includes('prime')) {
    const tr = t.insertRow();
    tr.insertCell().textContent = 're-made (run tunables)';
    for (const k of ['minFDE', 'minADE', 'MR']) Object.assign(tr.insertCell(), { className: 'num', textContent: fmt(k === 'MR' ? remade[k] === 1 : remade[k]) });
    const same = Math.abs(remade.minFDE - record.methods.prime.minFDE6) < 1e-9;
    $('run-sample-note').textContent = same ? 'reproduced: the re-made prediction gives the file\'s minFDE6'
      : 'not reproduced: the served model or code differs from the run\'s';
  } else $('run-sample-note').textContent = '';
  const liveK6 = live && live.metrics && live.metrics.k6;
  if (liveK6) {
    const tr = t.insertRow();
    tr.dataset.method = 'live';
    tr.insertCell().textContent = 'live re-run';
    for (const k of ['minFDE', 'minADE', 'MR']) Object.assign(tr.insertCell(), { className: 'num', textContent: fmt(k === 'MR' ? liveK6[k] === 1 : liveK6[k]) });
  }
  $('run-sample-table').replaceChildren(t);
  if (live && opened.started) {
    document.body.dataset.runSampleMs = String(Math.round(performance.now() - opened.started));
    opened.started = 0;
  }
}

// ---------- start ----------
async function start() {
  try {
    models = await getJson('/api/models');
    showModels();
  } catch { /* a server that does not report its models */ }
  try {
    runs.list = await getJson('/api/runs');
  } catch (e) { showError(e); return; }
  runs.byId = new Map(runs.list.map((r) => [r.id, r]));
  const tab = $('runs-tab');
  tab.textContent = `Runs (${runs.list.length})`;
  tab.hidden = false;
  tab.addEventListener('click', () => setPanelOpen($('runs-panel').hidden));
  $('run-sample-back').addEventListener('click', () => setPanelOpen(true));
  $('run-sample-close').addEventListener('click', () => { $('run-sample').hidden = true; opened = null; });
  window.addEventListener('prime:prediction', (e) => { liveResult = e.detail; drawRunSample(); remakeRunPrediction(opened, false); });
  if (!runs.list.length) {
    tab.title = 'no runs loaded: start prime serve with --runs PATH (a --per-sample file or an --out shard folder)';
    document.body.dataset.runsReady = 'true';
    return;
  }
  buildPanel();
  await selectRun(runs.list[0].id);
  document.body.dataset.runsReady = 'true';
}
start();
