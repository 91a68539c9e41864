// armtrack session replay (replay.html?session=ID): a recorded session in the 3-D scene of the
// live viewer (scene.js, not a copy), its frames from the replay API (docs/streaming.md,
// 'Replay API': the raw log through the same tracker, frames in the stream's JSON) fetched in
// windows of CHUNK_S seconds as playback or a seek needs them. Play/pause, seek, speed.
// window.armtrackReplay is what the browser test reads (the rendered hook tip from the scene graph).
import { adaptResolution, applyPose, camera, renderedJoints, renderer, resize, scene,
         setArmShape, setTable } from './scene.js';

const params = new URLSearchParams(location.search);
const session = params.get('session') || '';
const token = params.get('token') || '';
if (params.has('token')) {
  params.delete('token');
  history.replaceState(null, '', location.pathname + '?' + params.toString());
}
const el = (id) => document.getElementById(id);
function chip(id, text, cls) { const c = el(id); c.textContent = text; c.className = 'chip' + (cls ? ' ' + cls : ''); }

function api(path) {
  return fetch(path, { headers: token ? { Authorization: `Bearer ${token}` } : {},
                       credentials: 'same-origin' });
}
async function errorText(res) {
  try { return (await res.json()).error || `HTTP ${res.status}`; } catch { return `HTTP ${res.status}`; }
}

// Frames in windows [k·CHUNK_S − OVERLAP_S, (k+1)·CHUNK_S] of replay time, so that the frame at
// or before any time of window k is in it.
const CHUNK_S = 10;
const OVERLAP_S = 0.5;
const chunks = new Map();  // k → Promise of the frames (pose messages, oldest first)

const state = {
  session, ready: false, error: null, summary: null, t0: 0, duration: 0,
  time: 0, playing: false, speed: 1, shown: null, seeks: 0,
};

function chunk(k) {
  if (!chunks.has(k)) {
    const from = Math.max(0, k * CHUNK_S - OVERLAP_S);
    const to = (k + 1) * CHUNK_S;
    const url = `/api/replay/${encodeURIComponent(session)}/frames?from=${from}&to=${to}`;
    const get = async () => {
      const res = await api(url);
      if (res.status === 202) {  // being computed (again: a session still recording)
        await new Promise((r) => setTimeout(r, 300));
        return get();
      }
      if (!res.ok) throw new Error(await errorText(res));
      return (await res.json()).frames;
    };
    const p = get();
    p.catch(() => chunks.delete(k));  // asked again later
    chunks.set(k, p);
  }
  return chunks.get(k);
}
const loaded = new Map();  // k → frames, once chunk(k) resolved
function chunkNow(k) {
  if (loaded.has(k)) return loaded.get(k);
  chunk(k).then((f) => loaded.set(k, f), (e) => fail(e.message));
  return null;
}

/// The frame shown at replay time s within `frames`: the last at or before it (else the first).
function frameAt(frames, s) {
  const t = state.t0 + s;
  let lo = 0, hi = frames.length - 1;
  if (hi < 0) return null;
  if (frames[0].t > t) return frames[0];
  while (lo < hi) {
    const mid = (lo + hi + 1) >> 1;
    if (frames[mid].t <= t) lo = mid; else hi = mid - 1;
  }
  return frames[lo];
}

const fmt = (s) => {
  const m = Math.floor(s / 60);
  const r = s - 60 * m;
  return `${m}:${r < 10 ? '0' : ''}${r.toFixed(1)}`;
};

function show(m) {
  if (!m) return;
  applyPose(m);
  state.shown = { seq: m.seq, t: m.t, replay_t: m.t - state.t0, hook: m.joints.hook };
  el('hook-mm').textContent = (m.hook_open_mm ?? 0).toFixed(1);
  const flex = m.angles_rad ? m.angles_rad.elbow_flexion : null;
  el('elbow-deg').textContent = flex == null ? '—' : (flex * 180 / Math.PI).toFixed(0);
}

function showTime() {
  el('rp-time').textContent = `${fmt(state.time)} / ${fmt(state.duration)}`;
  if (!dragging) el('rp-seek').value = String(state.time);
}

function fail(message) {
  state.error = message;
  state.playing = false;
  chip('rp-state', message, 'bad');
  el('rp-play').textContent = 'Play';
}

/// Moves to replay time s (clamped) and shows its frame once its window is in.
async function seek(s) {
  state.time = Math.max(0, Math.min(state.duration, s));
  const k = Math.floor(state.time / CHUNK_S);
  const frames = await chunk(k);
  loaded.set(k, frames);
  show(frameAt(frames, state.time));
  state.seeks++;
  showTime();
  return state.shown;
}

function setPlaying(on) {
  if (!state.ready) return;
  if (on && state.time >= state.duration) state.time = 0;
  state.playing = on;
  el('rp-play').textContent = on ? 'Pause' : 'Play';
  chip('rp-state', on ? `playing ${state.speed}×` : 'paused', on ? 'ok' : '');
}

let dragging = false;
el('rp-play').addEventListener('click', () => setPlaying(!state.playing));
el('rp-seek').addEventListener('pointerdown', () => { dragging = true; });
el('rp-seek').addEventListener('pointerup', () => { dragging = false; });
el('rp-seek').addEventListener('input', (e) => { seek(parseFloat(e.target.value)).catch((x) => fail(x.message)); });
el('rp-speed').addEventListener('change', (e) => {
  state.speed = parseFloat(e.target.value) || 1;
  if (state.playing) setPlaying(true);
});

window.armtrackReplay = {
  state,
  seek,
  play: () => setPlaying(true),
  pause: () => setPlaying(false),
  /// The hook tip as the three.js scene graph draws it now (body frame, m).
  renderedHookTip: () => renderedJoints().hook,
};

async function load() {
  chip('rp-session', `session ${session}`);
  if (!/^[1-9][0-9]*$/.test(session)) return fail('no session: open replay.html?session=ID');
  for (;;) {
    const res = await api(`/api/replay/${session}`);
    if (res.status === 202) {
      chip('rp-state', 'preparing the replay from the raw log…', 'warn');
      await new Promise((r) => setTimeout(r, 300));
      continue;
    }
    if (!res.ok) return fail(await errorText(res));
    const s = await res.json();
    state.summary = s;
    state.t0 = s.t0_s;
    state.duration = s.duration_s;
    break;
  }
  const s = state.summary;
  chip('rp-session', `session ${s.session} · ${s.patient} · ${s.started_at.replace('T', ' ').replace('Z', '')}`);
  setArmShape(s.segments, s.imu_count);
  if (s.workspace) setTable(s.workspace);  // the table at the session's height
  el('rp-seek').max = String(state.duration);
  el('rp-seek').disabled = false;
  el('rp-play').disabled = false;
  await seek(0);
  state.ready = true;
  chip('rp-state', 'paused');
}
load().catch((e) => fail(e.message));

// Render loop: while playing, the replay time advances with the wall clock × speed; the frame
// at that time is shown as soon as its window is in (the next one is fetched ahead).
window.addEventListener('resize', resize);
let last = 0;
renderer.setAnimationLoop((now) => {
  adaptResolution(now);
  const dt = last ? (now - last) / 1000 : 0;
  last = now;
  if (state.playing && state.ready) {
    state.time = Math.min(state.duration, state.time + dt * state.speed);
    const k = Math.floor(state.time / CHUNK_S);
    const frames = chunkNow(k);
    if (frames) show(frameAt(frames, state.time));
    if ((k + 1) * CHUNK_S < state.duration) chunkNow(k + 1);  // ahead of time
    if (state.time >= state.duration) setPlaying(false);
    showTime();
  }
  renderer.render(scene, camera);
});
