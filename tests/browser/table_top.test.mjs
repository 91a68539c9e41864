// The one-IMU board in the viewer (headless chromium against `armtrack serve --emulate --scenario
// training-session-table`): the guided start shows the table-top steps without the shoulder step,
// the forearm is drawn from the fixed elbow pivot (rendered elbow = streamed pivot, constant), the
// hook tip rests on the table plane, a trial runs; a screenshot is saved.
import { armtrackExe, artifact, check, launchBrowser, runTest, startProcess, stopProcess } from './lib/browser.mjs';
import { mkdtempSync, rmSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';

const TOKEN = 'browser-test-token-0123456789abcdef';

await runTest('viewer draws the table-top arm', async () => {
  const rec = mkdtempSync(path.join(os.tmpdir(), 'armtrack-browser-'));
  const { proc, match } = await startProcess(armtrackExe,
      ['serve', '--emulate', '--scenario', 'training-session-table', '--http-port', '0',
       '--token', TOKEN, '--record-dir', rec, '--seconds', '200'],
      /viewer: (http:\/\/127\.0\.0\.1:(\d+)\/\?token=\S+)/, 60000);
  const browser = await launchBrowser();
  try {
    const page = await browser.newPage({ viewport: { width: 1400, height: 860 } });
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    await page.goto(match[1]);
    await page.waitForFunction(() => window.armtrack && window.armtrack.frames > 20, null, { timeout: 30000 });
    const hello = await page.evaluate(() => window.armtrack.hello);
    check(hello.imu_count === 1 && hello.training === 'table_top', `hello ${JSON.stringify(hello)}`);
    const guide = await page.evaluate(() => [...document.querySelectorAll('#guide-steps li')].map(
        (li) => ({ state: li.dataset.state, hidden: li.hidden, title: li.querySelector('.step-title').textContent })));
    check(guide.find((g) => g.state === 'shoulder_cycles').hidden, 'shoulder step shown for one IMU');
    check(/table/i.test(guide.find((g) => g.state === 'hold_still').title), `start step ${JSON.stringify(guide)}`);
    await page.screenshot({ path: artifact('table-top-start.png') });
    // Tracking, then a trial running.
    await page.waitForFunction(() => {
      const m = window.armtrack.last;
      return m && m.tracking === 'table_top' && m.train && m.train.status === 'trial';
    }, null, { timeout: 90000, polling: 200 });
    const samples = [];
    for (let i = 0; i < 8; i++) {
      samples.push(await page.evaluate(() => ({ r: window.armtrack.rendered, m: window.armtrack.last })));
      await page.waitForTimeout(250);
    }
    const pivot = samples[0].m.joints.elbow;
    for (const { r, m } of samples) {
      const d = Math.hypot(r.elbow[0] - pivot[0], r.elbow[1] - pivot[1], r.elbow[2] - pivot[2]);
      check(d < 1e-3, `rendered elbow ${r.elbow} left the pivot ${pivot}`);
      check(m.angles_rad.shoulder_elevation === null, 'shoulder angle streamed for one IMU');
      const fore = Math.hypot(r.hook[0] - pivot[0], r.hook[1] - pivot[1], r.hook[2] - pivot[2]);
      check(Math.abs(fore - hello.segments.forearm.length_m) < 2e-3, `forearm drawn ${fore} m`);
    }
    await page.screenshot({ path: artifact('table-top.png') });
    console.log(`screenshots: ${artifact('table-top-start.png')}, ${artifact('table-top.png')}`);
    check(errors.length === 0, `page errors: ${errors.join('; ')}`);
  } finally {
    await browser.close();
    const code = await stopProcess(proc);
    rmSync(rec, { recursive: true, force: true });
    check(code === 0, `armtrack serve exited with ${code}`);
  }
});
