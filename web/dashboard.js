// The therapist dashboard (docs/access.md, "Dashboard"): patients, each one's progress over
// sessions (uPlot, level shown), sessions and their trials, notes, the next plan, and the live
// session with an instruction to the patient. Talks to /api/clinic/ with the cookie the server set
// when the page was opened with ?token=…; units as in the trials CSV (s, m, mm, deg).
import uPlot from '/vendor/uplot/uPlot.esm.js';

const $ = (id) => document.getElementById(id);

// The token is in the cookie now (set by the server): out of the address bar and the history.
const params = new URLSearchParams(location.search);
if (params.has('token')) {
  params.delete('token');
  const rest = params.toString();
  history.replaceState(null, '', location.pathname + (rest ? '?' + rest : ''));
}

const EXERCISES = {
  reach: 'Reach', open_to_width: 'Open to width', grasp_and_place: 'Grasp and place',
  blocks: 'Box and blocks', range_of_motion: 'Range of motion',
};
const exerciseName = (e) => EXERCISES[e] || e;
const SHORT = { reach: 'reach', open_to_width: 'width', grasp_and_place: 'grasp', blocks: 'blocks',
                range_of_motion: 'range' };

// Metric groups: one chart each; `scale` converts the stored unit to the shown one.
const GROUPS = [
  { title: 'Success and level', unit: '%', range: [0, 100], metrics: [{ key: 'success_rate', label: 'succeeded (%)' }] },
  { title: 'Time per trial', unit: 's', metrics: [
    { key: 'movement_time_s', label: 'movement' }, { key: 'reach_s', label: 'reach' },
    { key: 'grasp_s', label: 'grasp' }, { key: 'transport_s', label: 'transport' },
    { key: 'release_s', label: 'release' }] },
  { title: 'Smoothness and path', unit: '', metrics: [
    { key: 'sparc', label: 'smoothness (SPARC, nearer 0 is smoother)' },
    { key: 'path_length_ratio', label: 'path length ratio (1 = straight)' },
    { key: 'peak_speed_mps', label: 'peak speed (m/s)' }] },
  { title: 'Accuracy', unit: 'mm', metrics: [
    { key: 'endpoint_error_m', label: 'endpoint error', scale: 1000 },
    { key: 'aperture_error_mm', label: 'hook opening error' },
    { key: 'aperture_overshoot_mm', label: 'hook overshoot' }] },
  { title: 'Range, blocks and drops', unit: '', metrics: [
    { key: 'rom_deg', label: 'range of motion (°)' }, { key: 'blocks_moved', label: 'blocks moved' },
    { key: 'drops', label: 'drops' }] },
];
const COLORS = ['#4fb3ff', '#3ecf8e', '#f5a623', '#c084fc', '#ff6b6b'];
const LEVEL_COLOR = '#e6edf3';

const state = { me: null, patients: [], patient: null, progress: null, sessions: [], plan: null,
                planItems: [], livePatient: '', liveTimer: 0, charts: [] };
window.dashboard = state;  // for the browser test

// ---------------------------------------------------------------------------------------------
// The API
function message(text, kind = 'bad') {
  const m = $('message');
  m.textContent = text;
  m.className = kind;
  m.hidden = !text;
}

async function api(path, options = {}) {
  const headers = options.body ? { 'Content-Type': 'application/json' } : {};
  const r = await fetch(path, { ...options, headers, credentials: 'same-origin' });
  const body = await r.json().catch(() => ({}));
  if (r.status === 401) message('Not signed in: open the dashboard link with your therapist token again.');
  if (r.status === 403) message(body.error || 'This token may not open the dashboard.');
  if (!r.ok) throw new Error(body.error || `${path}: ${r.status}`);
  return body;
}
const send = (path, method, data) => api(path, { method, body: JSON.stringify(data) });
const patientPath = (code, what) => `/api/clinic/patients/${encodeURIComponent(code)}/${what}`;

const fmt = (v, digits = 2) => (v === null || v === undefined || Number.isNaN(v) ? '–' : Number(v).toFixed(digits));
const day = (iso) => (iso ? iso.replace('T', ' ').replace('Z', '').slice(0, 16) : '–');
function cell(tr, text, cls) {
  const td = document.createElement('td');
  td.textContent = text;
  if (cls) td.className = cls;
  tr.appendChild(td);
  return td;
}

// ---------------------------------------------------------------------------------------------
// Patients
async function loadPatients() {
  const body = await api('/api/clinic/patients');
  state.patients = body.patients;
  state.livePatient = body.live_patient || '';
  const ul = $('patients');
  ul.replaceChildren();
  for (const p of body.patients) {
    const li = document.createElement('li');
    const b = document.createElement('button');
    b.dataset.code = p.code;
    b.innerHTML = '<span class="code"></span><span class="sub"></span>';
    b.querySelector('.code').textContent = p.code;
    b.querySelector('.sub').textContent =
        `${p.sessions} session${p.sessions === 1 ? '' : 's'}` + (p.last_session_at ? ` · last ${day(p.last_session_at).slice(0, 10)}` : '');
    if (p.live) {
      const live = document.createElement('span');
      live.className = 'chip ok';
      live.textContent = 'training now';
      b.appendChild(live);
    }
    b.addEventListener('click', () => selectPatient(p.code));
    li.appendChild(b);
    ul.appendChild(li);
  }
  if (!body.patients.length) ul.innerHTML = '<li class="muted">No patients yet.</li>';
}

async function selectPatient(code) {
  state.patient = code;
  for (const b of document.querySelectorAll('#patients button')) b.classList.toggle('current', b.dataset.code === code);
  $('no-patient').hidden = true;
  $('patient').hidden = false;
  $('patient-code').textContent = `Patient ${code}`;
  const p = state.patients.find((x) => x.code === code);
  $('patient-facts').textContent = p ? `prosthesis on the ${p.side} · added ${day(p.created_at).slice(0, 10)}` : '';
  message('');
  await loadProgress();
  await Promise.all([loadSessions(), loadNotes(), loadPlan()]);
  startLive();
}

// ---------------------------------------------------------------------------------------------
// Progress: x = session (in order), one chart per metric group, the level on the right axis.
function aggregate(rows, exercise) {
  const bySession = new Map();
  for (const r of rows) {
    if (exercise && r.exercise !== exercise) continue;
    if (!bySession.has(r.session)) bySession.set(r.session, { session: r.session, started_at: r.started_at, rows: [] });
    bySession.get(r.session).rows.push(r);
  }
  const points = [...bySession.values()];
  for (const p of points) {
    p.trials = p.rows.reduce((a, r) => a + r.trials, 0);
    p.successes = p.rows.reduce((a, r) => a + r.successes, 0);
    p.level = Math.max(...p.rows.map((r) => r.max_level));
    p.values = { success_rate: p.trials ? (100 * p.successes) / p.trials : null };
    // Each metric: the trial-weighted mean over the exercises that have it.
    for (const key of Object.keys(p.rows[0].means)) {
      let sum = 0;
      let n = 0;
      for (const r of p.rows) {
        if (r.means[key] === null) continue;
        sum += r.means[key] * r.trials;
        n += r.trials;
      }
      p.values[key] = n ? sum / n : null;
    }
  }
  return points;
}

function renderCharts() {
  for (const c of state.charts) c.destroy();
  state.charts = [];
  const box = $('charts');
  box.replaceChildren();
  const rows = state.progress ? state.progress.rows : [];
  const points = aggregate(rows, $('progress-exercise').value);
  $('progress-empty').hidden = points.length > 0;
  if (!points.length) return;
  const xs = points.map((_, i) => i + 1);
  const label = (i) => (points[i - 1] ? `#${points[i - 1].session}` : '');
  const tick = (i) => (points[i - 1] ? `#${points[i - 1].session}\n${points[i - 1].started_at.slice(5, 10)}` : '');
  const axis = { stroke: '#8b9bab', grid: { stroke: '#223041' }, ticks: { stroke: '#223041' } };
  for (const g of GROUPS) {
    const series = g.metrics.map((m) => points.map((p) => (p.values[m.key] === null || p.values[m.key] === undefined
      ? null : p.values[m.key] * (m.scale || 1))));
    const shown = g.metrics.filter((_, i) => series[i].some((v) => v !== null));
    if (!shown.length) continue;
    const el = document.createElement('div');
    el.className = 'chart';
    el.dataset.group = g.title;
    box.appendChild(el);
    const data = [xs];
    const opts = {
      title: g.title + (g.unit ? ` (${g.unit})` : ''), width: Math.max(300, el.clientWidth - 8), height: 220,
      scales: { x: { time: false, range: [0.5, xs.length + 0.5] }, level: { range: [0, 5.5] },
                ...(g.range ? { y: { range: g.range } } : {}) },
      axes: [
        { ...axis, splits: () => xs, values: (u, splits) => splits.map(tick), label: 'session', size: 58 },
        { ...axis, size: 54 },
        { ...axis, scale: 'level', side: 1, grid: { show: false }, label: 'level', size: 50,
          splits: () => [1, 2, 3, 4, 5] },
      ],
      series: [{ label: 'session', value: (u, v) => (v ? `${label(v)} · ${day(points[v - 1].started_at)}` : '') }],
      legend: { live: true },
    };
    g.metrics.forEach((m, i) => {
      if (!series[i].some((v) => v !== null)) return;
      data.push(series[i]);
      opts.series.push({ label: m.label, stroke: COLORS[i % COLORS.length], width: 2, spanGaps: true,
                         points: { show: true, size: 7 }, value: (u, v) => fmt(v) });
    });
    data.push(points.map((p) => p.level));
    opts.series.push({ label: 'level', scale: 'level', stroke: LEVEL_COLOR, width: 1.5, dash: [6, 4],
                       points: { show: true, size: 5 }, value: (u, v) => (v === null ? '–' : String(v)) });
    state.charts.push(new uPlot(opts, data, el));
  }
}

async function loadProgress() {
  state.progress = await api(patientPath(state.patient, 'progress'));
  const sel = $('progress-exercise');
  const keep = sel.value;
  const present = [...new Set(state.progress.rows.map((r) => r.exercise))];
  sel.replaceChildren(new Option('all exercises', ''), ...present.map((e) => new Option(exerciseName(e), e)));
  sel.value = present.includes(keep) ? keep : '';
  renderCharts();
}
$('progress-exercise').addEventListener('change', renderCharts);
let resizeTimer = 0;
window.addEventListener('resize', () => { clearTimeout(resizeTimer); resizeTimer = setTimeout(renderCharts, 200); });

// ---------------------------------------------------------------------------------------------
// Sessions and their trials
async function loadSessions() {
  const body = await api(patientPath(state.patient, 'sessions'));
  state.sessions = body.sessions;
  const tbody = $('sessions');
  tbody.replaceChildren();
  const noteSel = $('note-session');
  noteSel.replaceChildren(new Option('the patient in general', ''));
  for (const s of [...body.sessions].reverse()) {
    const tr = document.createElement('tr');
    tr.dataset.session = s.id;
    const items = (s.plan && s.plan.exercises) || [];
    cell(tr, `#${s.id}`);
    cell(tr, day(s.started_at));
    cell(tr, s.source);
    cell(tr, s.status, `status ${s.status}`);
    const names = [...new Set(items.map((i) => i.exercise))];
    cell(tr, names.map((e) => SHORT[e] || e).join(', ') || '–').title = names.map(exerciseName).join(', ');
    // Levels played (from the progress), else the plan's starting levels.
    const played = (state.progress ? state.progress.rows : []).filter((r) => r.session === s.id);
    const lo = played.length ? Math.min(...played.map((r) => r.min_level)) : Math.min(...items.map((i) => i.level));
    const hi = played.length ? Math.max(...played.map((r) => r.max_level)) : Math.max(...items.map((i) => i.level));
    cell(tr, items.length || played.length ? (lo === hi ? String(lo) : `${lo}–${hi}`) : '–', 'num');
    cell(tr, String(s.trials), 'num');
    cell(tr, s.trials ? `${s.successes} (${Math.round((100 * s.successes) / s.trials)}%)` : '–', 'num');
    const actions = cell(tr, '', 'actions');
    const show = document.createElement('button');
    show.textContent = 'Trials';
    show.addEventListener('click', () => toggleTrials(tr, s.id));
    const replay = document.createElement('a');
    replay.className = 'button';
    replay.textContent = 'Replay';
    replay.href = `/replay.html?session=${s.id}`;
    replay.target = '_blank';
    replay.rel = 'noopener';
    actions.append(show, ' ', replay);
    tbody.appendChild(tr);
    noteSel.appendChild(new Option(`session #${s.id} (${day(s.started_at).slice(0, 10)})`, String(s.id)));
  }
  if (!body.sessions.length) {
    const tr = document.createElement('tr');
    cell(tr, 'No sessions yet.', 'muted').colSpan = 9;
    tbody.appendChild(tr);
  }
}

async function toggleTrials(tr, id) {
  const next = tr.nextElementSibling;
  if (next && next.classList.contains('trials-row')) { next.remove(); return; }
  const body = await api(`/api/clinic/sessions/${id}/trials`);
  const row = document.createElement('tr');
  row.className = 'trials-row';
  const td = cell(row, '');
  td.colSpan = 9;
  const table = document.createElement('table');
  table.className = 'compact trials';
  table.innerHTML = '<thead><tr><th>#</th><th>exercise</th><th>level</th><th>result</th><th>movement time (s)</th>' +
      '<th>smoothness</th><th>endpoint error (mm)</th><th>range (°)</th></tr></thead><tbody></tbody>';
  for (const t of body.trials) {
    const r = document.createElement('tr');
    cell(r, String(t.trial));
    cell(r, exerciseName(t.exercise) + (t.movement ? ` (${t.movement.replace('_', ' ')})` : ''));
    cell(r, String(t.level), 'num');
    cell(r, t.success ? '✓ success' : `✗ ${t.outcome}`, t.success ? 'ok' : 'fail');
    cell(r, fmt(t.movement_time_s, 1), 'num');
    cell(r, fmt(t.sparc), 'num');
    cell(r, t.endpoint_error_m === null ? '–' : fmt(t.endpoint_error_m * 1000, 0), 'num');
    cell(r, fmt(t.rom_deg, 0), 'num');
    table.tBodies[0].appendChild(r);
  }
  if (!body.trials.length) table.tBodies[0].innerHTML = '<tr><td colspan="8" class="muted">No trials in this session.</td></tr>';
  td.appendChild(table);
  tr.after(row);
}

// ---------------------------------------------------------------------------------------------
// Notes
async function loadNotes() {
  const body = await api(patientPath(state.patient, 'notes'));
  const ul = $('notes');
  ul.replaceChildren();
  for (const n of [...body.notes].reverse()) {
    const li = document.createElement('li');
    const head = document.createElement('span');
    head.className = 'muted small';
    head.textContent = `${day(n.created_at)} · ${n.author}${n.session ? ` · session #${n.session}` : ''}`;
    const text = document.createElement('p');
    text.textContent = n.text;
    li.append(head, text);
    ul.appendChild(li);
  }
  if (!body.notes.length) ul.innerHTML = '<li class="muted">No notes yet.</li>';
}

$('note-form').addEventListener('submit', async (e) => {
  e.preventDefault();
  const text = $('note-text').value.trim();
  if (!text) return;
  const session = $('note-session').value;
  try {
    await send(patientPath(state.patient, 'notes'), 'POST', { text, ...(session ? { session: Number(session) } : {}) });
    $('note-text').value = '';
    $('note-result').textContent = 'Saved.';
    $('note-result').className = 'small ok';
    await loadNotes();
  } catch (err) {
    $('note-result').textContent = err.message;
    $('note-result').className = 'small bad';
  }
});

// ---------------------------------------------------------------------------------------------
// The next plan: exercises, levels and repetitions (other settings of an entry are kept as they
// were); the server checks it with the same parser as `--plan`.
function planFrom(plan) {
  state.planBase = plan || { exercises: [] };
  state.planItems = (state.planBase.exercises || []).map((i) => ({ ...i }));
  $('plan-rest').value = state.planBase.rest_s ?? 2;
  $('plan-adaptive').checked = !state.planBase.adaptive || state.planBase.adaptive.enabled !== false;
  renderPlan();
}

function renderPlan() {
  const tbody = $('plan-rows');
  tbody.replaceChildren();
  state.planItems.forEach((item, i) => {
    const tr = document.createElement('tr');
    const ex = document.createElement('select');
    for (const [k, name] of Object.entries(EXERCISES)) ex.appendChild(new Option(name, k));
    ex.value = item.exercise;
    ex.addEventListener('change', () => {
      // A movement or override of another exercise does not carry over.
      state.planItems[i] = { exercise: ex.value, level: item.level, repetitions: item.repetitions };
      renderPlan();
    });
    const level = document.createElement('input');
    Object.assign(level, { type: 'number', min: 1, max: 5, step: 1, value: item.level });
    level.addEventListener('input', () => { item.level = Number(level.value); });
    const reps = document.createElement('input');
    Object.assign(reps, { type: 'number', min: 1, max: 100, step: 1, value: item.repetitions ?? 1 });
    reps.addEventListener('input', () => { item.repetitions = Number(reps.value); });
    const del = document.createElement('button');
    del.type = 'button';
    del.textContent = 'Remove';
    del.addEventListener('click', () => { state.planItems.splice(i, 1); renderPlan(); });
    for (const c of [ex, level, reps, del]) { const td = document.createElement('td'); td.appendChild(c); tr.appendChild(td); }
    tbody.appendChild(tr);
  });
  if (!state.planItems.length) tbody.innerHTML = '<tr><td colspan="4" class="muted">No exercises: add one.</td></tr>';
}

function planJson() {
  const plan = { ...state.planBase };
  plan.rest_s = Number($('plan-rest').value);
  plan.adaptive = { ...(state.planBase.adaptive || {}), enabled: $('plan-adaptive').checked };
  plan.exercises = state.planItems;
  return plan;
}

async function loadPlan() {
  state.plan = await api(patientPath(state.patient, 'plan'));
  const p = state.plan;
  if (p.pending) {
    $('plan-status').textContent = `Prescribed by ${p.pending.author} on ${day(p.pending.created_at)}; ` +
        'the next session starts with it.';
  } else {
    $('plan-status').textContent = 'Nothing prescribed: the next session plays its own plan. ' +
        'Edit below and prescribe to change that.';
  }
  planFrom(p.pending ? p.pending.plan : (p.last_played || p.default));
  $('plan-result').textContent = '';
}

$('plan-add').addEventListener('click', () => {
  state.planItems.push({ exercise: 'reach', level: 1, repetitions: 3 });
  renderPlan();
});
$('plan-from-last').addEventListener('click', () => planFrom(state.plan.last_played || state.plan.default));
$('plan-from-default').addEventListener('click', () => planFrom(state.plan.default));
$('plan-save').addEventListener('click', async () => {
  const result = $('plan-result');
  try {
    const body = await send(patientPath(state.patient, 'plan'), 'PUT', planJson());
    await loadPlan();
    result.textContent = `Prescribed (plan ${body.id}): ${state.planItems.length} exercise(s), ` +
        `${state.planItems.reduce((a, i) => a + (i.repetitions || 1), 0)} trials.`;
    result.className = 'small ok';
  } catch (err) {
    result.textContent = `Not saved: ${err.message}`;
    result.className = 'small bad';
  }
});

// ---------------------------------------------------------------------------------------------
// The live session of this server's patient: polled once a second while that patient is open.
const STATUS_WORDS = { waiting_calibration: 'start calibration', rest: 'resting',
                       return_to_start: 'back to the start', trial: 'in a trial', paused: 'paused',
                       done: 'plan finished' };

function renderLive(body) {
  const t = body.training;
  $('live-state').textContent = body.running ? (STATUS_WORDS[t.now.status] || t.now.status) : 'not running';
  $('live-state').className = 'chip ' + (body.running ? 'ok' : '');
  const dl = $('live-now');
  dl.replaceChildren();
  const add = (k, v) => { const dt = document.createElement('dt'); dt.textContent = k; const dd = document.createElement('dd'); dd.textContent = v; dl.append(dt, dd); };
  const tbody = $('live-trials');
  tbody.replaceChildren();
  if (!body.running) { $('live-summary').textContent = ''; return; }
  const now = t.now;
  add('exercise', now.exercise ? exerciseName(now.exercise) : '–');
  add('level', String(now.level));
  add('trial', now.trial ? String(now.trial) : '–');
  add('phase', now.phase && now.phase !== 'none' ? now.phase : '–');
  add('time left', now.time_left_s === null ? '–' : `${fmt(now.time_left_s, 0)} s`);
  add('session', `${t.session} (this run)`);
  for (const r of t.trials.slice(-6).reverse()) {
    const tr = document.createElement('tr');
    cell(tr, String(r.trial));
    cell(tr, exerciseName(r.exercise));
    cell(tr, String(r.level), 'num');
    cell(tr, r.success ? '✓' : `✗ ${r.outcome}`, r.success ? 'ok' : 'fail');
    cell(tr, `${fmt(r.movement_time_s, 1)} s`, 'num');
    tbody.appendChild(tr);
  }
  const s = t.summary || {};
  $('live-summary').textContent = t.trials.length
    ? `${s.successes ?? t.trials.filter((r) => r.success).length} of ${s.trials ?? t.trials.length} trials succeeded so far.`
    : 'No trials finished yet in this session.';
}

async function pollLive() {
  if (state.patient !== state.livePatient) return;
  try { renderLive(await api('/api/clinic/live')); } catch { /* shown by api() */ }
}
function startLive() {
  clearInterval(state.liveTimer);
  // The clinic server has no live session at all: say so instead of an empty panel.
  const none = state.me && state.me.no_live_session;
  $('live-none').hidden = !none;
  $('live-body').hidden = !!none;
  $('instruction-form').hidden = !!none;
  if (none) {
    $('live').hidden = false;
    $('live-state').textContent = 'none';
    $('live-state').className = 'chip';
    $('live-none').textContent = `${none[0].toUpperCase()}${none.slice(1)}: the therapist follows a patient live on the patient's own server (its dashboard) or through the clinic's MQTT broker.`;
    return;
  }
  const live = !!state.livePatient && state.patient === state.livePatient;
  $('live').hidden = !live;
  if (!live) return;
  pollLive();
  state.liveTimer = setInterval(pollLive, 1000);
}

$('instruction-text').addEventListener('input', () => {
  $('instruction-count').textContent = `${$('instruction-text').value.length} / 200`;
});
$('instruction-form').addEventListener('submit', async (e) => {
  e.preventDefault();
  const text = $('instruction-text').value.trim();
  if (!text) return;
  const out = $('instruction-result');
  try {
    await send('/api/clinic/live/instruction', 'POST', { text });
    out.textContent = `Sent at ${new Date().toLocaleTimeString()}.`;
    out.className = 'small ok';
    $('instruction-text').value = '';
    $('instruction-count').textContent = '0 / 200';
  } catch (err) {
    out.textContent = `Not sent: ${err.message}`;
    out.className = 'small bad';
  }
});

// ---------------------------------------------------------------------------------------------
try {
  state.me = await api('/api/clinic/me');
  $('who').textContent = `signed in as ${state.me.label} (${state.me.role})`;
  await loadPatients();
  const wanted = params.get('patient');
  const first = state.patients.find((p) => p.code === wanted) || state.patients.find((p) => p.live) ||
      (state.patients.length === 1 ? state.patients[0] : null);
  if (first) await selectPatient(first.code);
  state.ready = true;
} catch (err) {
  if ($('message').hidden) message(err.message);
}
