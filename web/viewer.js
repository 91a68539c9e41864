// armtrack viewer: the live pose stream (docs/streaming.md) drives the 3-D scene (scene.js: the
// room, the patient, the tracked arm with its split hook), the exercises (training.js: objects,
// instructions, feedback, results, controls) and VR (xr.js); this file connects, plots the IMU
// values and the hook opening, shows the link status and the guided start, and offers a
// read-only therapist view of a remote server.
import uPlot from '/vendor/uplot/uPlot.esm.js';
import { adaptResolution, applyPose, arm, camera, renderStats, renderedJoints, renderer, resize, scene,
         setArmShape } from './scene.js';
import { createTraining } from './training.js';
import { reanchor, setupXR, updateXR, xr } from './xr.js';

// ---------------------------------------------------------------------------------------------
// Connection parameters: ?token=… (from the URL armtrack prints), ?server=wss://…/stream for the
// therapist view, ?decimate=N. The token is removed from the address bar once read.
const params = new URLSearchParams(location.search);
let token = params.get('token') || '';
let remoteUrl = params.get('server') || '';
const decimate = Math.max(1, parseInt(params.get('decimate') || '1', 10) || 1);
if (params.has('token')) {
  params.delete('token');
  const rest = params.toString();
  history.replaceState(null, '', location.pathname + (rest ? '?' + rest : ''));
}

// ---------------------------------------------------------------------------------------------
// Plots: the last 10 s of the chosen IMU's gyro (°/s) and accelerometer (m/s²), and the hook
// opening (mm). Degrees only here, at the display edge.
const WINDOW_S = 10;
const plotEl = { gyr: document.getElementById('plot-gyr'), acc: document.getElementById('plot-acc'),
                 hook: document.getElementById('plot-hook') };
const axisStyle = { stroke: '#8b9bab', grid: { stroke: '#223041' }, ticks: { stroke: '#223041' } };
function makePlot(el, title, labels, colors) {
  const series = [{ label: 't (s)' }];
  labels.forEach((l, i) => series.push({ label: l, stroke: colors[i], width: 1.3 }));
  const opts = { title, width: el.clientWidth || 390, height: 120, series,
                 scales: { x: { time: false } }, axes: [axisStyle, { ...axisStyle, size: 46 }],
                 legend: { live: false }, cursor: { show: false } };
  return new uPlot(opts, [[], ...labels.map(() => [])], el);
}
const xyz = ['#ff6b6b', '#3ecf8e', '#4fb3ff'];
const plots = {
  gyr: makePlot(plotEl.gyr, 'gyro (°/s)', ['x', 'y', 'z'], xyz),
  acc: makePlot(plotEl.acc, 'accelerometer (m/s²)', ['x', 'y', 'z'], xyz),
  hook: makePlot(plotEl.hook, 'hook opening (mm)', ['opening'], ['#f5a623']),
};
const series = { gyr: [[], [], [], []], acc: [[], [], [], []], hook: [[], []] };
let plotSegment = 'forearm';
document.getElementById('plot-segment').addEventListener('change', (e) => {
  plotSegment = e.target.value;
  for (const s of [series.gyr, series.acc]) for (const a of s) a.length = 0;
});
function resizePlots() {
  for (const [k, p] of Object.entries(plots)) p.setSize({ width: plotEl[k].clientWidth || 390, height: 120 });
}
function pushPlots(m) {
  const imu = m.imu && m.imu[plotSegment];
  const t = m.t;
  if (imu) {
    const d = 180 / Math.PI;
    series.gyr[0].push(t); series.acc[0].push(t);
    for (let i = 0; i < 3; i++) { series.gyr[i + 1].push(imu.gyr[i] * d); series.acc[i + 1].push(imu.acc[i]); }
  }
  series.hook[0].push(t); series.hook[1].push(m.hook_open_mm ?? null);
  for (const s of Object.values(series)) {
    while (s[0].length && s[0][0] < t - WINDOW_S) for (const a of s) a.shift();
    if (s[0].length && s[0][s[0].length - 1] > t + 1) for (const a of s) a.length = 0;  // new session
  }
}

// ---------------------------------------------------------------------------------------------
// Status and the guided start
const el = (id) => document.getElementById(id);
function chip(id, text, cls) { const c = el(id); c.textContent = text; c.className = 'chip' + (cls ? ' ' + cls : ''); }
const STEPS = ['hold_still', 'elbow_cycles', 'shoulder_cycles', 'tracking'];
const REPS = { elbow_cycles: 3, shoulder_cycles: 2 };
/// The guided start of the board: two IMUs (N-pose, elbow, shoulder) or the forearm alone
/// (table-top: forearm on the table, three lifts; no shoulder step).
const GUIDE_TABLE_TOP = {
  hold_still: ['Rest the forearm on the table', 'elbow on the pad, forearm pointing straight ahead — 5 s'],
  elbow_cycles: ['Lift the hand three times', 'elbow stays on the pad, lift and lower the hand'],
};
const guideDefault = {};
function setGuide(tableTop) {
  document.querySelectorAll('#guide-steps li').forEach((li) => {
    const st = li.dataset.state;
    const title = li.querySelector('.step-title'), hint = li.querySelector('.step-hint');
    if (!guideDefault[st]) guideDefault[st] = [title.textContent, hint.textContent];
    const words = (tableTop && GUIDE_TABLE_TOP[st]) || guideDefault[st];
    title.textContent = words[0];
    hint.textContent = words[1];
    li.hidden = tableTop && st === 'shoulder_cycles';
  });
}
function showCalibration(cal) {
  const idx = STEPS.indexOf(cal.state);
  document.querySelectorAll('#guide-steps li').forEach((li, i) => {
    li.classList.toggle('done', i < idx || (cal.state === 'tracking' && i === idx));
    li.classList.toggle('current', i === idx);
    const bar = li.querySelector('.bar > div');
    if (bar && i === idx) bar.style.width = `${Math.round(100 * (cal.progress || 0))}%`;
    if (bar && i > idx) bar.style.width = '0%';
  });
  const reps = REPS[cal.state];
  const label = cal.state.replace('_', ' ') +
      (reps ? ` ${Math.min(reps, Math.floor((cal.progress || 0) * reps))}/${reps}` :
       cal.state === 'tracking' ? '' : ` ${Math.round(100 * (cal.progress || 0))}%`);
  chip('st-cal', label, cal.state === 'tracking' ? 'ok' : 'warn');
}

// ---------------------------------------------------------------------------------------------
// The stream
const state = { last: null, frames: 0, seqGaps: 0, lastSeq: -1, rendered: null, hello: null,
                rxTimes: [], socket: null, connected: false, render: renderStats, xr };
window.armtrack = state;  // for the browser test and the curious

// The training API of the page's own server (the cookie, or the token of the URL).
function api(path, options = {}) {
  const headers = { ...(options.body ? { 'Content-Type': 'application/json' } : {}),
                    ...(token ? { Authorization: `Bearer ${token}` } : {}) };
  return fetch(path, { ...options, headers, credentials: 'same-origin' });
}
const training = createTraining({ api, remote: !!remoteUrl });
state.training = training.state;
setupXR(el('xr-button'));

// A therapist's instruction (the dashboard's live panel): a banner until the patient presses OK.
// The server repeats the latest to a page that (re)connects: one already dismissed stays away.
const instructionKey = (m) => `armtrack-instruction:${m.session}:${m.at_s}:${m.text}`;
function showInstruction(m) {
  state.instruction = m;
  if (sessionStorage.getItem(instructionKey(m))) return;
  el('therapist-message-text').textContent = m.text;
  el('therapist-message').querySelector('.from').textContent =
      `Message from your therapist${m.from ? ` (${m.from})` : ''}`;
  el('therapist-message').hidden = false;
}
el('therapist-message-ok').addEventListener('click', () => {
  el('therapist-message').hidden = true;
  if (state.instruction) sessionStorage.setItem(instructionKey(state.instruction), '1');
});

function onMessage(text) {
  const m = JSON.parse(text);
  if (m.type === 'hello') {
    state.hello = m;
    setArmShape(m.segments, m.imu_count);
    setGuide(arm.tableTop);
    training.onHello(m);
    return;
  }
  if (m.type === 'train_geometry') { training.onGeometry(m); return; }
  if (m.type === 'train') { training.onTrain(m); return; }
  if (m.type === 'instruction') { showInstruction(m); return; }
  if (m.type === 'error') { console.warn('armtrack server:', m.message); return; }
  if (m.type !== 'pose') return;
  if (state.lastSeq >= 0 && m.seq !== state.lastSeq + decimate) state.seqGaps++;
  state.lastSeq = m.seq;
  state.frames++;
  if (m.calibration && m.calibration.state === 'tracking' &&
      !(state.last && state.last.calibration && state.last.calibration.state === 'tracking')) reanchor();
  state.last = m;
  const now = performance.now();
  state.rxTimes.push(now);
  while (state.rxTimes.length && state.rxTimes[0] < now - 2000) state.rxTimes.shift();
  pushPlots(m);
}

function connect() {
  const own = `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/stream`;
  const base = remoteUrl || own;
  const q = new URLSearchParams();
  if (token) q.set('token', token);
  if (decimate > 1) q.set('decimate', String(decimate));
  const url = base + (q.toString() ? (base.includes('?') ? '&' : '?') + q.toString() : '');
  let ws;
  try { ws = new WebSocket(url); } catch (e) { chip('st-conn', 'bad server URL', 'bad'); return; }
  state.socket = ws;
  chip('st-conn', 'connecting…', 'warn');
  ws.onopen = () => { state.connected = true; chip('st-conn', remoteUrl ? 'remote · connected' : 'connected', 'ok'); };
  ws.onmessage = (e) => onMessage(e.data);
  ws.onclose = (e) => {
    state.connected = false;
    if (state.socket !== ws) return;
    chip('st-conn', e.code === 1006 ? 'disconnected — retrying' : `closed (${e.code}) — retrying`, 'bad');
    setTimeout(connect, 1500);
  };
}

function setRemote(url, tok) {
  remoteUrl = url;
  token = tok;
  const badge = el('mode-badge');
  badge.textContent = remoteUrl ? 'therapist · read-only' : 'live';
  badge.classList.toggle('remote', !!remoteUrl);
  const old = state.socket;
  state.socket = null;
  if (old) old.close();
  state.lastSeq = -1;
  connect();
}
el('remote-form').addEventListener('submit', (e) => {
  e.preventDefault();
  setRemote(el('remote-url').value.trim(), el('remote-token').value.trim());
});
if (remoteUrl) el('remote-url').value = remoteUrl;
setRemote(remoteUrl, token);

// ---------------------------------------------------------------------------------------------
// Render loop (three.js' animation loop: the window's frames on a screen, the headset's in VR):
// the newest pose each frame; plots and status a few times a second.
window.addEventListener('resize', () => { resize(); resizePlots(); });
let lastUi = 0;
function frame(now) {
  adaptResolution(now);
  updateXR();
  const m = state.last;
  if (m) {
    applyPose(m);
    state.rendered = { seq: m.seq, ...renderedJoints(), hook_open_mm: m.hook_open_mm };
  }
  if (m) training.update(m, now);
  renderer.render(scene, camera);
  if (now - lastUi > 250 && m) {
    lastUi = now;
    for (const k of Object.keys(plots)) plots[k].setData(series[k]);
    const link = m.link || {};
    chip('st-rate', `${(link.rate_hz || 0).toFixed(1)} Hz`, link.state === 'streaming' ? 'ok' : 'warn');
    const lost = (link.lost || 0) + (link.dropped || 0);
    // lost: on the serial link; dropped: by the pipeline; skipped: frames this viewer missed.
    chip('st-lost', `lost ${link.lost || 0} · dropped ${link.dropped || 0} · skipped ${state.seqGaps}`,
         lost || state.seqGaps ? 'warn' : 'ok');
    chip('st-latency', `latency ${(m.latency_ms ?? 0).toFixed(2)} ms`,
         (m.latency_ms ?? 0) < 10 ? 'ok' : 'warn');
    showCalibration(m.calibration || { state: 'hold_still', progress: 0 });
    el('hook-mm').textContent = (m.hook_open_mm ?? 0).toFixed(1);
    const flex = m.angles_rad ? m.angles_rad.elbow_flexion : null;
    el('elbow-deg').textContent = flex == null ? '—' : (flex * 180 / Math.PI).toFixed(0);
  }
}
renderer.setAnimationLoop(frame);
