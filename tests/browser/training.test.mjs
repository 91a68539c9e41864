// The training scene in headless chromium against `armtrack demo` (the simulated patient doing the
// default plan): the page shows at least five completed trials with their points, /api/trials
// returns them with every TrialResult field, the page renders at the display's frame rate
// (measured from requestAnimationFrame), the big controls reach the engine, "Enter VR" appears
// with a (mocked) WebXR immersive-vr and stays hidden without, and screenshots are saved.
import { armtrackExe, artifact, check, launchBrowser, rawStatus, runTest, startProcess, stopProcess } from './lib/browser.mjs';
import { mkdtempSync, rmSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';

const TOKEN = 'browser-training-token-0123456789ab';
// Every TrialResult field (docs/training.md, "Trials CSV").
const FIELDS = ['exercise', 'level', 'start_s', 'end_s', 'success', 'movement_time_s', 'reach_s',
  'grasp_s', 'transport_s', 'release_s', 'path_length_ratio', 'peak_speed_mps', 'sparc',
  'endpoint_error_m', 'aperture_error_mm', 'aperture_overshoot_mm', 'drops', 'rom_deg',
  'blocks_moved', 'outcome', 'movement', 'trial'];


/// Frames per second from requestAnimationFrame over `ms`.
const measureFps = (page, ms) => page.evaluate((ms) => new Promise((resolve) => {
  let n = 0;
  let t0 = 0;
  const f = (t) => {
    if (!t0) t0 = t; else n++;
    if (t - t0 < ms) requestAnimationFrame(f); else resolve((1000 * n) / (t - t0));
  };
  requestAnimationFrame(f);
}), ms);

await runTest('training scene shows the exercises, results and VR entry', async () => {
  const rec = mkdtempSync(path.join(os.tmpdir(), 'armtrack-training-'));
  const { proc, match } = await startProcess(armtrackExe,
      ['demo', '--http-port', '0', '--token', TOKEN, '--record-dir', rec, '--seconds', '280'],
      /viewer: (http:\/\/127\.0\.0\.1:(\d+)\/\?token=\S+)/);
  const url = match[1];
  const port = Number(match[2]);
  const browser = await launchBrowser();
  const t0 = Date.now();
  try {
    const page = await browser.newPage({ viewport: { width: 1400, height: 860 } });
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    await page.goto(url);
    await page.waitForFunction(() => window.armtrack && window.armtrack.frames > 20, null, { timeout: 30000 });
    const hello = await page.evaluate(() => window.armtrack.hello);
    check(hello.training === 'free_space', `hello.training = ${hello.training}`);
    check(hello.source === 'emulated:training-session', `the demo plays ${hello.source}`);
    // Without WebXR immersive-vr (headless chromium has none): no VR button.
    await page.waitForTimeout(500);
    check(await page.locator('#xr-button').isHidden(), 'Enter VR shown without immersive-vr');

    // The first trial: a reach, with its target drawn — a screenshot as the patient sees it.
    // (The page draws what the last pose message says at its next animation frame.)
    await page.waitForFunction(() => {
      const t = window.armtrack.last && window.armtrack.last.train;
      return t && t.status === 'trial' && t.exercise === 'reach' &&
             document.getElementById('instruction').textContent === 'Reach for the green ball';
    }, null, { timeout: 90000, polling: 20 });
    await page.screenshot({ path: artifact('training-reach.png') });

    // Rendering: frames per second from requestAnimationFrame while the exercise runs.
    // The target is 60 fps. Chromium without a GPU renders WebGL in software (SwiftShader) and
    // composites the canvas by read-back, which on a shared machine is far below a headset's or
    // a PC's GPU (docs/streaming.md, "The viewer", has what was measured): there the test only
    // checks that the scene keeps rendering (≥ 10 fps after the adaptive
    // resolution settled) and reports what it measured; with a GPU it checks the 60 fps.
    await page.waitForTimeout(6000);  // the adaptive resolution settles
    const fps = await measureFps(page, 5000);
    const render = await page.evaluate(() => window.armtrack.render);
    const gl = await page.evaluate(() => {
      const c = document.createElement('canvas').getContext('webgl');
      const ext = c && c.getExtension('WEBGL_debug_renderer_info');
      return ext ? c.getParameter(ext.UNMASKED_RENDERER_WEBGL) : 'unknown';
    });
    const software = /swiftshader|llvmpipe|software/i.test(gl);
    console.log(`requestAnimationFrame: ${fps.toFixed(1)} fps over 5 s (render loop ${render.fps.toFixed(1)} fps, ` +
                `pixel ratio ${render.pixelRatio.toFixed(2)}, viewport 1400×860, WebGL renderer ${gl})`);
    check(fps >= (software ? 10 : 60), `the scene renders at ${fps.toFixed(1)} fps on ${gl}`);

    // Five completed trials (success, timeout or drop) in the page's results, with points.
    await page.waitForFunction(() => {
      const rows = [...document.querySelectorAll('#trials-body tr')];
      return rows.length >= 5;
    }, null, { timeout: 150000, polling: 250 });
    await page.waitForSelector('#result-card:not([hidden])', { timeout: 20000 });
    await page.screenshot({ path: artifact('training-result.png') });
    const rows = await page.evaluate(() => [...document.querySelectorAll('#trials-body tr')]
        .map((tr) => [...tr.children].map((td) => td.textContent)));
    console.log(`${rows.length} trials in the page after ${((Date.now() - t0) / 1000).toFixed(0)} s: ` +
                rows.map((r) => `${r[1]} ${r[3]} ${r[5]} pts`).join('; '));
    for (const r of rows) check(/^\d+$/.test(r[5]), `trial ${r[0]} has no points: ${r}`);
    check(rows.filter((r) => r[3] === '✓').length >= 3, `successes in the page: ${rows.map((r) => r[3])}`);

    // /api/trials: the same trials, every field.
    const res = await fetch(`http://127.0.0.1:${port}/api/trials`, { headers: { Authorization: `Bearer ${TOKEN}` } });
    check(res.status === 200, `/api/trials answered ${res.status}`);
    const body = await res.json();
    const done = body.trials.filter((r) => r.outcome !== 'aborted');
    check(done.length >= rows.length, `/api/trials has ${done.length} trials, the page ${rows.length}`);
    for (const r of body.trials) for (const f of FIELDS) check(f in r, `trial ${r.trial} lacks ${f}`);
    for (const [i, row] of rows.entries()) {
      check(Number(row[0]) === done[i].trial && (row[3] === '✓') === done[i].success,
            `page row ${row} vs ${JSON.stringify(done[i])}`);
    }
    check(body.summary && body.summary.trials >= 5, `summary: ${JSON.stringify(body.summary)}`);
    check((await fetch(`http://127.0.0.1:${port}/api/trials`)).status === 401, '/api/trials without token');

    // A foreign page may not press the buttons; the page itself may (pause, then resume).
    const post = (origin) => `POST /api/control HTTP/1.1\r\nHost: 127.0.0.1:${port}\r\nOrigin: ${origin}\r\n` +
        `Authorization: Bearer ${TOKEN}\r\nContent-Type: application/json\r\nContent-Length: 18\r\n` +
        `Connection: close\r\n\r\n{"action":"pause"}`;
    check(await rawStatus(port, post('http://evil.example')) === 403, 'control from a foreign origin accepted');
    await page.click('#btn-pause');
    await page.waitForFunction(() => window.armtrack.last.train.status === 'paused', null, { timeout: 5000 });
    check((await page.locator('#instruction').textContent()).startsWith('Paused'), 'paused instruction');
    await page.click('#btn-pause');
    await page.waitForFunction(() => window.armtrack.last.train.status !== 'paused', null, { timeout: 5000 });
    const feedback = await page.evaluate(() => window.armtrack.training.feedback.map((f) => f.kind));
    check(feedback.includes('success'), `feedback played: ${feedback}`);
    check(errors.length === 0, `page errors: ${errors.join('; ')}`);

    // A browser that offers immersive VR (mocked navigator.xr): the button appears and asks for
    // an 'immersive-vr' session when pressed.
    const vr = await browser.newPage({ viewport: { width: 1200, height: 800 } });
    await vr.addInitScript(() => {
      window.__xrRequests = [];
      Object.defineProperty(navigator, 'xr', {
        configurable: true,
        value: {
          isSessionSupported: async (mode) => mode === 'immersive-vr',
          requestSession: async (mode) => { window.__xrRequests.push(mode); throw new Error('no headset in the test'); },
          addEventListener() {}, removeEventListener() {},
        },
      });
    });
    await vr.goto(url);
    await vr.waitForSelector('#xr-button:not([hidden])', { timeout: 10000 });
    await vr.click('#xr-button');
    await vr.waitForFunction(() => window.__xrRequests.length > 0, null, { timeout: 5000 });
    check((await vr.evaluate(() => window.__xrRequests[0])) === 'immersive-vr', 'requested session mode');
    await vr.screenshot({ path: artifact('training-vr-button.png') });
  } finally {
    await browser.close();
    const code = await stopProcess(proc);
    rmSync(rec, { recursive: true, force: true });
    check(code === 0, `armtrack demo exited with ${code}`);
  }
});
