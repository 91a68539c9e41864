// Session replay in headless chromium: a simulated session is recorded into a temporary store
// (`armtrack demo --patient`), then replay.html?session=ID, served by a second `demo` on the same
// store, seeks to three times; the hook tip the three.js scene graph draws there must match, to
// 1 mm, the offline tracker's hook tip at the same pose time — from `armtrack convert` (raw log →
// IMU CSV) and `armtrack arm` (offline tracker), not through the replay's code path. Play/pause
// move and hold the time; a session not the patient's is 403, no token 401. Screenshot saved.
import { armtrackExe, artifact, check, launchBrowser, runTest, startProcess, stopProcess } from './lib/browser.mjs';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';

const TOKEN = 'replay-test-token-0123456789abcdef';
const run = (...args) => execFileSync(armtrackExe, args, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });

/// The pose CSV of `armtrack arm`: rows of {t, hook: [x, y, z]}.
function readPoses(file) {
  const [head, ...rows] = readFileSync(file, 'utf8').trim().split('\n');
  const cols = head.split(',');
  const at = (name) => cols.indexOf(name);
  const [it, ix, iy, iz, ic] = ['t', 'hook_x', 'hook_y', 'hook_z', 'calibrated'].map(at);
  check(it >= 0 && ix >= 0 && ic >= 0, `pose CSV columns: ${head}`);
  return rows.map((r) => {
    const v = r.split(',').map(Number);
    return { t: v[it], hook: [v[ix], v[iy], v[iz]], calibrated: v[ic] === 1 };
  });
}

await runTest('replay of a recorded session', async () => {
  const dir = mkdtempSync(path.join(os.tmpdir(), 'armtrack-replay-'));
  const db = path.join(dir, 'armtrack.db');
  let server = null;
  const browser = await launchBrowser();
  try {
    run('patient', 'add', 'RP-1', '--db', db);
    // Record: the simulated patient's start protocol and the first exercises (about 45 s).
    const rec = await startProcess(armtrackExe,
        ['demo', '--patient', 'RP-1', '--db', db, '--http-port', '0', '--record-dir', path.join(dir, 'rec'),
         '--seconds', '45'], /armtrack demo: stopping/, 120000);
    if (rec.proc.exitCode === null) await new Promise((resolve) => rec.proc.on('exit', resolve));
    const list = run('session', 'list', '--db', db);
    const id = Number(list.split('\n').find((l) => l.includes('RP-1')).trim().split(/\s+/)[0]);
    check(id > 0, `session list: ${list}`);
    const session = JSON.parse(run('session', 'export', String(id), '--format', 'json', '--db', db));
    check(session.raw_log_sha256, 'the recorded session has no SHA-256');

    // The reference: the raw log as an IMU CSV through the offline tracker.
    writeFileSync(path.join(dir, 'arm.json'), JSON.stringify(session.arm_config));
    run('convert', '--input', session.raw_log, '--output', path.join(dir, 'imu'));
    run('arm', '--input', path.join(dir, 'imu.csv'), '--config', path.join(dir, 'arm.json'),
        '--output', path.join(dir, 'poses.csv'));
    const poses = readPoses(path.join(dir, 'poses.csv'));
    check(poses.length > 1000, `${poses.length} offline poses`);

    // Serve: a second session of the same patient, whose token may replay the patient's sessions.
    server = await startProcess(armtrackExe,
        ['demo', '--patient', 'RP-1', '--db', db, '--http-port', '0', '--token', TOKEN,
         '--record-dir', path.join(dir, 'rec2'), '--seconds', '240'],
        /viewer: http:\/\/127\.0\.0\.1:(\d+)\//);
    const port = Number(server.match[1]);
    const base = `http://127.0.0.1:${port}`;
    const auth = { headers: { Authorization: `Bearer ${TOKEN}` } };
    check((await fetch(`${base}/api/replay/${id}`)).status === 401, 'replay without a token');
    // Not this patient's (here: no such session): 403, whatever the id.
    check((await fetch(`${base}/api/replay/${id + 1000}`, auth)).status === 403, 'unknown session not 403');

    const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    await page.goto(`${base}/replay.html?session=${id}&token=${TOKEN}`);
    await page.waitForFunction(() => window.armtrackReplay && (window.armtrackReplay.state.ready ||
                                                                window.armtrackReplay.state.error),
                               null, { timeout: 60000 });
    const st = await page.evaluate(() => window.armtrackReplay.state);
    check(!st.error, `replay error: ${st.error}`);
    check(st.duration > 20, `replay lasts ${st.duration} s`);

    // Three seeks into the tracked part (after the start protocol), backwards and forwards.
    const tracked = poses.filter((p) => p.calibrated);
    check(tracked.length > 500, `${tracked.length} calibrated offline poses`);
    const tStart = tracked[0].t - st.t0;
    const tEnd = tracked[tracked.length - 1].t - st.t0;
    for (const frac of [0.8, 0.2, 0.5]) {
      const s = tStart + frac * (tEnd - tStart);
      const shown = await page.evaluate((x) => window.armtrackReplay.seek(x), s);
      const tip = await page.evaluate(() => window.armtrackReplay.renderedHookTip());
      check(Math.abs(shown.replay_t - s) < 0.05, `seek ${s} s showed ${shown.replay_t} s`);
      let best = poses[0];
      for (const p of poses) if (Math.abs(p.t - shown.t) < Math.abs(best.t - shown.t)) best = p;
      check(Math.abs(best.t - shown.t) < 1e-6, `no offline pose at t = ${shown.t} (nearest ${best.t})`);
      const d = Math.hypot(tip[0] - best.hook[0], tip[1] - best.hook[1], tip[2] - best.hook[2]);
      console.log(`seek ${s.toFixed(2)} s: t = ${shown.t.toFixed(3)} s, rendered hook ${tip.map((v) => v.toFixed(4))}, ` +
                  `offline ${best.hook.map((v) => v.toFixed(4))}, ${(d * 1000).toFixed(3)} mm`);
      check(d < 1e-3, `rendered hook tip ${d * 1000} mm from the offline tracker's at t = ${shown.t}`);
    }

    // Play moves the time on, pause holds it.
    const t0 = await page.evaluate(() => window.armtrackReplay.state.time);
    await page.click('#rp-play');
    await page.waitForTimeout(1500);
    const t1 = await page.evaluate(() => window.armtrackReplay.state.time);
    check(t1 > t0 + 0.5, `playing moved the time from ${t0} to ${t1}`);
    await page.click('#rp-play');
    const t2 = await page.evaluate(() => window.armtrackReplay.state.time);
    await page.waitForTimeout(700);
    const t3 = await page.evaluate(() => window.armtrackReplay.state.time);
    check(t3 === t2, `paused, the time moved from ${t2} to ${t3}`);
    check((await page.textContent('#rp-play')) === 'Play', 'the button does not offer Play when paused');

    await page.evaluate((x) => window.armtrackReplay.seek(x), 0.8 * st.duration);
    await page.waitForTimeout(300);
    await page.screenshot({ path: artifact('replay.png') });
    console.log(`screenshot: ${artifact('replay.png')}`);
    check(errors.length === 0, `page errors: ${errors.join('; ')}`);
  } finally {
    await browser.close();
    if (server) await stopProcess(server.proc);
    rmSync(dir, { recursive: true, force: true });
  }
});
