// armtrack viewer, the exercises: draws what the exercise engine reports (docs/streaming.md,
// "Training"; docs/training.md) — targets, the cup, blocks and the Box-and-Blocks partition on the
// table, the start zone — and tells the patient what to do in plain words, with an aperture or
// range gauge, the time left, level and points, sounds and colour flashes for success, drops and
// time-outs, a result card after each trial, the list of trials and a summary at the end, and the
// big controls (start, pause, next, recalibrate → POST /api/control). The engine decides; this
// file only shows.
import * as THREE from '/vendor/three/build/three.module.js';
import { TABLE_DROP, setTable, toThree, world } from './scene.js';

const $ = (id) => document.getElementById(id);

const EXERCISE_NAMES = {
  reach: 'Reach', open_to_width: 'Open to width', grasp_and_place: 'Cup: grasp and place',
  blocks: 'Box and Blocks', range_of_motion: 'Range of motion',
};
const MOVEMENT_WORDS = {
  elbow_flexion: 'Bend your elbow as far as you can, then straighten it',
  shoulder_flexion: 'Raise your arm forward as high as you can, then lower it',
  shoulder_abduction: 'Raise your arm out to the side as high as you can, then lower it',
};
const OUTCOME_WORDS = {
  success: '✓ Well done!', timeout: '✗ Time is up', drop: '✗ Dropped', aborted: 'Stopped',
  skipped: 'Skipped',
};
const CALIBRATION_WORDS = {
  hold_still: 'Stand still with your arm hanging down',
  elbow_cycles: 'Bend and straighten your elbow three times',
  shoulder_cycles: 'Raise your straight arm forward twice',
};
/// The one-IMU board's start (table-top: the elbow on its pad).
const CALIBRATION_WORDS_TABLE_TOP = {
  hold_still: 'Rest your forearm on the table, pointing straight ahead, and keep still',
  elbow_cycles: 'Keep the elbow on the pad and lift your hand off the table three times',
};

/// Points of a trial: 10 × level for a success; Box and Blocks also 2 × level per block moved.
export function trialPoints(r) {
  if (r.outcome === 'aborted' || r.outcome === 'skipped') return 0;
  const blocks = r.exercise === 'blocks' ? 2 * r.level * (r.blocks_moved || 0) : 0;
  return (r.success ? 10 * r.level : 0) + blocks;
}

// ---------------------------------------------------------------------------------------------
// Sounds (WebAudio; the browser allows them after the first click or key press).
let audioCtx = null;
function audio() {
  if (!audioCtx) {
    const Ctx = window.AudioContext || window.webkitAudioContext;
    if (!Ctx) return null;
    audioCtx = new Ctx();
  }
  if (audioCtx.state === 'suspended') audioCtx.resume().catch(() => {});
  return audioCtx;
}
document.addEventListener('pointerdown', audio, { once: true });
document.addEventListener('keydown', audio, { once: true });
function tone(freq, at, dur, { type = 'sine', gain = 0.18, to = freq } = {}) {
  const ctx = audio();
  if (!ctx) return;
  const t = ctx.currentTime + at;
  const osc = ctx.createOscillator();
  const g = ctx.createGain();
  osc.type = type;
  osc.frequency.setValueAtTime(freq, t);
  osc.frequency.exponentialRampToValueAtTime(to, t + dur);
  g.gain.setValueAtTime(0.0001, t);
  g.gain.exponentialRampToValueAtTime(gain, t + 0.01);
  g.gain.exponentialRampToValueAtTime(0.0001, t + dur);
  osc.connect(g).connect(ctx.destination);
  osc.start(t);
  osc.stop(t + dur + 0.02);
}
const SOUNDS = {
  success: () => { tone(660, 0, 0.15); tone(880, 0.12, 0.15); tone(1320, 0.24, 0.35); },
  drop: () => { tone(140, 0, 0.35, { type: 'triangle', gain: 0.35, to: 45 }); },
  timeout: () => { tone(440, 0, 0.3, { type: 'square', gain: 0.06 }); tone(330, 0.3, 0.5, { type: 'square', gain: 0.06, to: 220 }); },
  grasp: () => { tone(1200, 0, 0.05, { type: 'square', gain: 0.05 }); },
  release: () => { tone(880, 0, 0.12); },
  start: () => { tone(520, 0, 0.08, { gain: 0.08 }); },
  level: () => { tone(523, 0, 0.12); tone(659, 0.1, 0.12); tone(784, 0.2, 0.12); tone(1047, 0.3, 0.3); },
};

// ---------------------------------------------------------------------------------------------
// 3-D objects of the exercise, rebuilt for each trial's geometry.
const group = new THREE.Group();
world.add(group);
const M = {
  target: new THREE.MeshLambertMaterial({ color: 0x2ecc71, emissive: 0x0b4d24 }),
  targetHold: new THREE.MeshLambertMaterial({ color: 0xf4d03f, emissive: 0x6b5a0c }),
  zone: new THREE.MeshBasicMaterial({ color: 0x2ecc71, transparent: true, opacity: 0.45, depthWrite: false }),
  start: new THREE.MeshBasicMaterial({ color: 0x4fb3ff, transparent: true, opacity: 0.55, depthWrite: false }),
  cup: new THREE.MeshLambertMaterial({ color: 0xe74c3c }),
  cupHeld: new THREE.MeshLambertMaterial({ color: 0xff7f50, emissive: 0x401000 }),
  block: new THREE.MeshLambertMaterial({ color: 0x3498db }),
  blockHeld: new THREE.MeshLambertMaterial({ color: 0x5dade2, emissive: 0x0a2a40 }),
  placed: new THREE.MeshLambertMaterial({ color: 0x27ae60 }),
  partition: new THREE.MeshLambertMaterial({ color: 0xf2f2f2, emissive: 0x222222 }),  // stands out from the table
  spot: new THREE.MeshBasicMaterial({ color: 0x1f3a52, transparent: true, opacity: 0.6, depthWrite: false }),
  shadow: new THREE.MeshBasicMaterial({ color: 0x000000, transparent: true, opacity: 0.25, depthWrite: false }),
};
const CUP_HEIGHT = 0.10;
let built = { key: '', targets: [], zone: null, startRing: null, objects: new Map() };

function disc(radius, material, y = 0.002) {
  const m = new THREE.Mesh(new THREE.CircleGeometry(radius, 40), material);
  m.rotation.x = -Math.PI / 2;
  m.position.y = y;
  return m;
}

/// Drawn table height (body z) for objects: the table plane minus TABLE_DROP.
let tableTop = -0.30 - TABLE_DROP;

function buildGeometry(g, key) {
  group.clear();
  built = { key, targets: [], zone: null, startRing: null, objects: new Map() };
  if (!g) return;
  if (g.start) {
    const ring = new THREE.Mesh(new THREE.RingGeometry(g.start.radius_m * 0.75, g.start.radius_m, 40), M.start);
    ring.rotation.x = -Math.PI / 2;
    ring.position.copy(toThree([g.start.position[0], g.start.position[1], tableTop + 0.003]));
    group.add(ring);
    built.startRing = ring;
  }
  if (g.exercise === 'reach') {
    for (const t of g.targets) {
      const s = new THREE.Mesh(new THREE.SphereGeometry(t.radius_m, 24, 16), M.target);
      s.position.copy(toThree(t.position));
      group.add(s);
      const shadow = disc(t.radius_m * 0.9, M.shadow);
      shadow.position.copy(toThree([t.position[0], t.position[1], tableTop + 0.002]));
      group.add(shadow);
      built.targets.push(s);
    }
  } else if (g.exercise === 'grasp_and_place' && g.targets[0]) {
    const t = g.targets[0];
    const z = disc(t.radius_m, M.zone);
    z.position.copy(toThree([t.position[0], t.position[1], tableTop + 0.002]));
    group.add(z);
    built.zone = z;
  }
  if (g.partition) {
    const p = g.partition;
    const wall = new THREE.Mesh(new THREE.BoxGeometry(p.thickness_m, TABLE_DROP + p.height_m, p.length_m), M.partition);
    const foot = p.position;
    wall.position.copy(toThree([foot[0], foot[1], tableTop + (TABLE_DROP + p.height_m) / 2]));
    // Align the box's length (three z) with the partition direction in the table plane.
    const dir = toThree(p.direction).setY(0).normalize();
    wall.quaternion.setFromUnitVectors(new THREE.Vector3(0, 0, 1), dir);
    group.add(wall);
    for (const s of g.supply) {
      const spot = disc(g.width_mm / 1000 * 0.9, M.spot);
      spot.position.copy(toThree([s[0], s[1], tableTop + 0.002]));
      group.add(spot);
    }
    const dest = disc(0.06, M.zone);
    dest.position.copy(toThree([g.compartments.destination[0], g.compartments.destination[1], tableTop + 0.002]));
    group.add(dest);
  }
}

function objectMesh(o) {
  const w = o.width_mm / 1000;
  const m = o.kind === 'cup'
    ? new THREE.Mesh(new THREE.CylinderGeometry(w / 2, w * 0.42, CUP_HEIGHT, 28), M.cup)
    : new THREE.Mesh(new THREE.BoxGeometry(w, w, w), M.block);
  if (o.kind === 'cup') {
    const handle = new THREE.Mesh(new THREE.TorusGeometry(0.022, 0.006, 8, 20), M.cup);
    handle.position.set(-w / 2 - 0.012, 0.005, 0);
    m.add(handle);
  }
  group.add(m);
  return m;
}

/// Places the objects the pose's state lists (a held one at the hook). An object's position is
/// its grasp point; it is drawn standing on the table below it, TABLE_DROP under the table plane.
function placeObjects(objects) {
  const seen = new Set();
  for (const o of objects) {
    seen.add(o.id);
    let m = built.objects.get(o.id);
    if (!m) { m = objectMesh(o); built.objects.set(o.id, m); }
    const half = o.kind === 'cup' ? CUP_HEIGHT / 2 : o.width_mm / 2000;
    const p = o.position;
    m.position.copy(toThree([p[0], p[1], p[2] - TABLE_DROP + half]));
    m.material = o.placed ? M.placed : o.held ? (o.kind === 'cup' ? M.cupHeld : M.blockHeld)
                                             : (o.kind === 'cup' ? M.cup : M.block);
  }
  for (const [id, m] of built.objects) {
    if (!seen.has(id)) { group.remove(m); built.objects.delete(id); }
  }
}

// ---------------------------------------------------------------------------------------------
// The training panel.
export function createTraining({ api, remote }) {
  const t = {
    enabled: false, tableTop: false, session: 0, workspace: null, geometry: null, geometryKey: '',
    trials: new Map(),  // "session:trial" → TrialResult
    feedback: [],       // what was played (for the browser test): {kind, t}
    summary: null, rom: { trial: 0, min: Infinity, max: -Infinity },
  };

  function flash(kind) {
    const f = $('flash');
    f.className = '';
    void f.offsetWidth;  // restart the animation
    f.className = 'flash-' + kind;
    t.feedback.push({ kind, at: performance.now() });
    if (t.feedback.length > 100) t.feedback.shift();
    if (SOUNDS[kind]) SOUNDS[kind]();
  }

  async function control(action) {
    try {
      const r = await api('/api/control', { method: 'POST', body: JSON.stringify({ action }) });
      const body = await r.json().catch(() => ({}));
      if (!r.ok) toast(body.error || `${action}: ${r.status}`);
    } catch (e) { toast(`${action}: ${e.message}`); }
  }
  for (const [id, action] of [['btn-start', 'start'], ['btn-next', 'next'], ['btn-recal', 'recalibrate']]) {
    $(id).addEventListener('click', () => control(action));
  }
  $('btn-pause').addEventListener('click', () => control($('btn-pause').dataset.action || 'pause'));
  $('summary-again').addEventListener('click', () => { $('summary-card').hidden = true; control('start'); });
  $('summary-close').addEventListener('click', () => { $('summary-card').hidden = true; });
  $('controls').hidden = !!remote;

  let toastTimer = 0;
  function toast(text) {
    const el = $('toast');
    el.textContent = text;
    el.hidden = false;
    clearTimeout(toastTimer);
    toastTimer = setTimeout(() => { el.hidden = true; }, 3500);
  }

  function addTrial(session, r) {
    if (r.outcome === 'aborted') return;
    t.trials.set(`${session}:${r.trial}`, { ...r, session });
    renderTrials();
  }
  function renderTrials() {
    const rows = [...t.trials.values()].filter((r) => r.session === t.session)
                                       .sort((a, b) => a.trial - b.trial);
    const body = $('trials-body');
    body.replaceChildren(...rows.map((r) => {
      const tr = document.createElement('tr');
      tr.className = r.success ? 'ok' : 'fail';
      tr.dataset.trial = r.trial;
      const cells = [r.trial, EXERCISE_NAMES[r.exercise] || r.exercise, r.level,
                     r.success ? '✓' : (r.outcome === 'skipped' ? '–' : '✗'),
                     r.movement_time_s == null ? '—' : r.movement_time_s.toFixed(1) + ' s', trialPoints(r)];
      for (const c of cells) { const td = document.createElement('td'); td.textContent = c; tr.appendChild(td); }
      return tr;
    }));
    const total = rows.reduce((s, r) => s + trialPoints(r), 0);
    const ok = rows.filter((r) => r.success).length;
    $('session-total').textContent = rows.length ? `${ok} of ${rows.length} successful · ${total} points` : 'no trials yet';
    t.points = total;
  }

  function resultCard(r) {
    const card = $('result-card');
    const lines = [];
    if (r.movement_time_s != null) lines.push(['Movement time', `${r.movement_time_s.toFixed(1)} s`]);
    if (r.endpoint_error_m != null) lines.push(['Accuracy', `${(100 * r.endpoint_error_m).toFixed(1)} cm off`]);
    if (r.aperture_error_mm != null) lines.push(['Opening', `${r.aperture_error_mm >= 0 ? '+' : ''}${r.aperture_error_mm.toFixed(1)} mm`]);
    if (r.drops) lines.push(['Drops', String(r.drops)]);
    if (r.blocks_moved != null) lines.push(['Blocks moved', String(r.blocks_moved)]);
    if (r.rom_deg != null) lines.push(['Range', `${r.rom_deg.toFixed(0)}°`]);
    if (r.sparc != null) lines.push(['Smoothness', r.sparc > -1.6 ? 'smooth' : r.sparc > -2.2 ? 'a little jerky' : 'jerky']);
    lines.push(['Points', String(trialPoints(r))]);
    card.replaceChildren();
    const h = document.createElement('h3');
    h.textContent = `${EXERCISE_NAMES[r.exercise] || r.exercise} · level ${r.level}`;
    const o = document.createElement('div');
    o.className = 'outcome ' + (r.success ? 'ok' : 'fail');
    o.textContent = OUTCOME_WORDS[r.outcome] || r.outcome;
    const dl = document.createElement('dl');
    for (const [k, v] of lines) {
      const dt = document.createElement('dt'); dt.textContent = k;
      const dd = document.createElement('dd'); dd.textContent = v;
      dl.append(dt, dd);
    }
    card.append(h, o, dl);
    card.hidden = false;
    clearTimeout(card.timer);
    card.timer = setTimeout(() => { card.hidden = true; }, 4500);
  }

  function summaryCard(s) {
    t.summary = s;
    const rows = [...t.trials.values()].filter((r) => r.session === t.session);
    const total = rows.reduce((a, r) => a + trialPoints(r), 0);
    $('summary-text').textContent =
        `${s.successes} of ${s.trials} trials successful · ${total} points` +
        (s.blocks_moved ? ` · ${s.blocks_moved} blocks moved` : '');
    const list = $('summary-list');
    list.replaceChildren(...s.exercises.map((e) => {
      const li = document.createElement('li');
      const lv = e.final_level > e.start_level ? ` — level ${e.start_level} → ${e.final_level} ▲`
               : e.final_level < e.start_level ? ` — level ${e.start_level} → ${e.final_level}` : ` — level ${e.final_level}`;
      li.textContent = `${EXERCISE_NAMES[e.exercise] || e.exercise}: ${e.successes} of ${e.trials}${lv}`;
      return li;
    }));
    $('summary-card').hidden = false;
  }

  function onEvent(session, e) {
    if (session !== t.session) { t.session = session; renderTrials(); }
    switch (e.type) {
      case 'session_start': t.summary = null; $('summary-card').hidden = true; break;
      case 'trial_start': flash('start'); break;
      case 'grasp': flash('grasp'); break;
      case 'release': flash('release'); break;
      case 'drop': flash('drop'); break;
      case 'level_change':
        if (e.level > e.previous_level) { flash('level'); toast(`Level up! Now level ${e.level}`); }
        else toast(`Level ${e.level}: a little easier`);
        break;
      case 'trial_end': {
        const r = e.result;
        addTrial(session, r);
        if (r.outcome === 'success') flash('success');
        else if (r.outcome === 'timeout') flash('timeout');
        if (r.outcome !== 'aborted') resultCard(r);
        break;
      }
      case 'session_end': summaryCard(e.summary); break;
      default: break;
    }
  }

  async function loadTrials() {
    if (remote) return;
    try {
      const r = await api('/api/trials');
      if (!r.ok) return;
      const body = await r.json();
      t.session = body.session;
      for (const tr of body.trials) addTrial(body.session, tr);
      if (body.status === 'done' && body.summary) summaryCard(body.summary);
    } catch { /* the stream still shows new trials */ }
  }

  function instruction(st, g, m) {
    const cal = m.calibration || {};
    if (cal.state && cal.state !== 'tracking')
      return (t.tableTop ? CALIBRATION_WORDS_TABLE_TOP : CALIBRATION_WORDS)[cal.state] || 'Getting ready…';
    switch (st.status) {
      case 'waiting_calibration': return 'Getting ready…';
      case 'paused': return 'Paused — press Resume when you are ready';
      case 'done': return 'Well done! The session is complete';
      case 'rest': return `Rest a moment${g ? ' — next: ' + (EXERCISE_NAMES[g.exercise] || g.exercise) : ''}`;
      case 'return_to_start':
        return g && g.exercise === 'open_to_width' ? 'Close your hook'
             : g && g.exercise === 'range_of_motion' ? 'Get ready' : 'Bring your hook to the blue ring';
      default: break;
    }
    if (!g) return '';
    const p = st.phase;
    switch (g.exercise) {
      case 'reach': return p === 'hold' ? 'Hold it there…' : 'Reach for the green ball';
      case 'open_to_width': return p === 'hold' ? 'Hold it steady…' : `Open your hook to ${g.aperture_mm} mm (the green band)`;
      case 'grasp_and_place':
        return p === 'grasp' ? 'Close your hook on the cup'
             : p === 'transport' ? 'Carry the cup to the green circle'
             : p === 'release' ? 'Open your hook to put the cup down'
             : 'Open your hook and reach for the cup';
      case 'blocks': return `Move the blocks over the wall, one at a time (${st.score} of ${g.goal_blocks})`;
      case 'range_of_motion': return MOVEMENT_WORDS[g.movement] || 'Move as far as you can';
      default: return '';
    }
  }

  // The gauge: open-to-width, grasping (the band the hook must close into) and range of motion.
  function gauge(st, g, m) {
    const el = $('gauge');
    if (!g || !(st.status === 'trial' || st.status === 'return_to_start' || st.status === 'rest')) { el.hidden = true; return; }
    let max, lo, hi, mark, wide, label;
    const open = m.hook_open_mm ?? 0;
    if (g.exercise === 'open_to_width') {
      max = 70; lo = g.aperture_mm - g.tolerance_mm; hi = g.aperture_mm + g.tolerance_mm; mark = open;
      label = `hook ${open.toFixed(0)} mm · goal ${g.aperture_mm} ± ${g.tolerance_mm} mm`;
    } else if (g.exercise === 'grasp_and_place' || g.exercise === 'blocks') {
      max = 90; lo = g.width_mm - g.tolerance_mm; hi = g.width_mm + g.tolerance_mm; mark = open; wide = hi;
      label = `hook ${open.toFixed(0)} mm · open past the dashed line, close into the band`;
    } else if (g.exercise === 'range_of_motion' && st.status === 'trial') {
      const a = m.angles_rad || {};
      const deg = (g.movement === 'elbow_flexion' ? a.elbow_flexion : a.shoulder_elevation) * 180 / Math.PI;
      if (t.rom.trial !== st.trial) t.rom = { trial: st.trial, min: Infinity, max: -Infinity };
      if (Number.isFinite(deg)) { t.rom.min = Math.min(t.rom.min, deg); t.rom.max = Math.max(t.rom.max, deg); }
      const range = Math.max(0, t.rom.max - t.rom.min);
      max = g.target_deg * 1.3; lo = g.target_deg; hi = max; mark = range;
      label = `range ${range.toFixed(0)}° · goal ${g.target_deg.toFixed(0)}°`;
    } else { el.hidden = true; return; }
    el.hidden = false;
    const pct = (v) => `${Math.max(0, Math.min(100, (100 * v) / max))}%`;
    const band = $('gauge-band');
    band.style.left = pct(lo);
    band.style.width = `calc(${pct(hi)} - ${pct(lo)})`;
    $('gauge-mark').style.left = pct(mark);
    const inside = mark >= lo && mark <= hi;
    $('gauge-mark').classList.toggle('inside', inside);
    $('gauge-wide').hidden = wide == null;
    if (wide != null) $('gauge-wide').style.left = pct(wide);
    $('gauge-label').textContent = label;
  }

  function update(m, now) {
    const st = m && m.train;
    $('training').hidden = !t.enabled;
    if (!t.enabled || !st) return;
    if (st.session !== t.session) { t.session = st.session; renderTrials(); }
    const g = t.geometry && t.geometry.trial === st.trial && t.geometrySession === st.session ? t.geometry : null;
    const key = g ? `${st.session}:${g.trial}` : '';
    if (key !== built.key) buildGeometry(g, key);
    placeObjects(st.objects || []);
    const pulse = 1 + 0.06 * Math.sin(now / 180);
    for (const s of built.targets) {
      s.material = st.phase === 'hold' ? M.targetHold : M.target;
      s.scale.setScalar(st.status === 'trial' ? pulse : 0.85);
    }
    if (built.startRing) built.startRing.visible = st.status === 'rest' || st.status === 'return_to_start';
    $('instruction').textContent = instruction(st, g, m);
    $('train-level').textContent = `Level ${st.level}`;
    $('train-score').textContent = `${t.points || 0} points` + (g && g.exercise === 'blocks' && st.status === 'trial' ? ` · ${st.score} blocks` : '');
    $('train-trial').textContent = st.trial ? `Trial ${st.trial}` : '';
    const limit = g ? g.time_limit_s : 0;
    const bar = $('time-bar');
    if (st.time_left_s != null && limit > 0) {
      bar.hidden = false;
      const f = st.time_left_s / limit;
      bar.firstElementChild.style.width = `${(100 * f).toFixed(1)}%`;
      bar.classList.toggle('low', f < 0.25);
      $('time-left').textContent = `${Math.ceil(st.time_left_s)} s`;
    } else if (st.rest_left_s != null) {
      bar.hidden = true;
      $('time-left').textContent = `${Math.ceil(st.rest_left_s)} s`;
    } else {
      bar.hidden = true;
      $('time-left').textContent = '';
    }
    const pause = $('btn-pause');
    const paused = st.status === 'paused';
    pause.textContent = paused ? 'Resume' : 'Pause';
    pause.dataset.action = paused ? 'resume' : 'pause';
    gauge(st, g, m);
  }

  return {
    state: t,
    onHello(hello) {
      t.enabled = !!hello.training;
      t.tableTop = hello.imu_count === 1;
      t.geometry = null;
      $('training').hidden = !t.enabled;
      if (t.enabled) loadTrials();
    },
    onGeometry(msg) {
      t.workspace = msg.workspace;
      t.geometry = msg.geometry;
      t.geometrySession = msg.session;
      if (msg.workspace) {
        tableTop = msg.workspace.table_z_m - TABLE_DROP;
        setTable(msg.workspace);
      }
    },
    onTrain(msg) {
      const e = msg.event;
      if (e.type === 'trial_start' && e.geometry) { t.geometry = e.geometry; t.geometrySession = msg.session; }
      onEvent(msg.session, e);
    },
    update,
  };
}
