// The therapist's workplace at the clinic (docs/clinic.md) in headless chromium: a home store
// with three simulated sessions (`armtrack simulate` + `armtrack train --patient`) uploads them
// with `armtrack sync` over HTTPS to `armtrack clinic serve` (SQLite clinic store, a self-signed
// certificate made here with openssl); the therapist opens the clinic's dashboard with a
// therapist token of the clinic's store and sees the synced patient's progress over the three
// sessions, and the live panel says there is no live session on the clinic server. The home
// system's (patient) token gets 403 on the dashboard, no token 401. Screenshot: clinic.png.
import { spawnSync } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { armtrackExe, artifact, check, launchBrowser, runTest, startProcess, stopProcess } from './lib/browser.mjs';

const PATIENT = 'P-CLIN';

function run(cmd, args) {
  const r = spawnSync(cmd, args, { encoding: 'utf8' });
  check(r.status === 0, `${cmd} ${args.join(' ')} exited ${r.status}: ${r.stderr}${r.stdout}`);
  return r;
}
const armtrack = (args) => run(armtrackExe, args).stdout;

await runTest('clinic server: the therapist sees the synced patient over HTTPS', async () => {
  const dir = mkdtempSync(path.join(os.tmpdir(), 'armtrack-clinic-'));
  const clinicDb = path.join(dir, 'clinic.db');
  const homeDb = path.join(dir, 'home.db');
  const cert = path.join(dir, 'cert.pem');
  let clinic = null;
  const browser = await launchBrowser();
  try {
    run('openssl', ['req', '-x509', '-newkey', 'rsa:2048', '-nodes', '-days', '1', '-subj', '/CN=127.0.0.1',
                    '-addext', 'subjectAltName=IP:127.0.0.1,DNS:localhost',
                    '-keyout', path.join(dir, 'key.pem'), '-out', cert]);
    // The clinic's store: the patient, its home system's token, a therapist's token.
    armtrack(['patient', 'add', PATIENT, '--side', 'left', '--db', clinicDb]);
    const home = armtrack(['token', 'add', '--role', 'patient', '--patient', PATIENT, '--label', `home-${PATIENT}`,
                           '--db', clinicDb]).trim();
    const therapist = armtrack(['token', 'add', '--role', 'therapist', '--label', 'dr-clinic', '--db', clinicDb]).trim();
    check(/^[0-9a-f]{48}$/.test(home) && /^[0-9a-f]{48}$/.test(therapist), 'tokens');

    // Three sessions at home.
    armtrack(['patient', 'add', PATIENT, '--side', 'left', '--db', homeDb]);
    for (const seed of [6, 7, 8]) {
      const sim = path.join(dir, `sim${seed}`);
      armtrack(['simulate', '--scenario', 'training-session', '--seed', String(seed), '--output', sim]);
      run(armtrackExe, ['train', '--input', path.join(sim, 'imu.csv'), '--config', path.join(sim, 'arm.json'),
                        '--plan', path.join(sim, 'plan.json'), '--output', path.join(sim, 'trials.csv'),
                        '--patient', PATIENT, '--db', homeDb]);
    }

    const started = await startProcess(armtrackExe,
        ['clinic', 'serve', '--db', clinicDb, '--port', '0', '--tls-cert', cert, '--tls-key', path.join(dir, 'key.pem'),
         '--data-dir', path.join(dir, 'clinic-data'), '--seconds', '240'],
        /dashboard: (https:\/\/127\.0\.0\.1:\d+)\//);
    clinic = started.proc;
    const base = started.match[1];

    const sync = spawnSync(armtrackExe, ['sync', '--to', base, '--token', home, '--ca', cert, '--db', homeDb],
                           { encoding: 'utf8' });
    const said = sync.stdout + sync.stderr;
    check(sync.status === 0 && said.includes('sync: 3 stored'), `sync: ${said}`);
    console.log(said.split('\n').find((l) => l.includes('3 stored')));

    // Roles, in a context of its own (no cookie from the dashboard's).
    const probe = await browser.newContext({ ignoreHTTPSErrors: true });
    check((await probe.request.get(`${base}/dashboard.html`)).status() === 401, 'dashboard without a token');
    const asHome = await probe.request.get(`${base}/dashboard.html`, { headers: { Authorization: `Bearer ${home}` } });
    check(asHome.status() === 403, `dashboard with the home token: ${asHome.status()}`);
    check((await asHome.text()).includes('This page is for therapists'), 'a readable 403 page');
    const api = await probe.request.get(`${base}/api/clinic/patients`, { headers: { Authorization: `Bearer ${home}` } });
    check(api.status() === 403, `clinic API with the home token: ${api.status()}`);
    await probe.close();

    // The therapist over HTTPS (the test's self-signed certificate is accepted by the context).
    const context = await browser.newContext({ ignoreHTTPSErrors: true, viewport: { width: 1440, height: 1000 } });
    const page = await context.newPage();
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    await page.goto(`${base}/dashboard.html?token=${therapist}&patient=${PATIENT}`);
    await page.waitForFunction(() => window.dashboard && window.dashboard.ready, null, { timeout: 20000 });
    check((await page.locator('#who').textContent()).includes('dr-clinic'), 'signed-in label');
    await page.waitForSelector('#charts .chart canvas');
    const charts = await page.evaluate(() => window.dashboard.charts.map((u) => ({
      title: u.root.querySelector('.u-title').textContent, n: u.data[0].length })));
    console.log('charts: ' + charts.map((c) => `${c.title} [${c.n} sessions]`).join('; '));
    check(charts.length >= 4, `${charts.length} charts`);
    for (const c of charts) check(c.n === 3, `${c.title}: ${c.n} sessions, not the 3 synced`);
    const sessions = await page.locator('#sessions tr[data-session]').count();
    check(sessions === 3, `${sessions} sessions listed`);
    // The live panel: said plainly, no error, no instruction box.
    await page.waitForSelector('#live-none:not([hidden])');
    const none = await page.locator('#live-none').textContent();
    check(none.startsWith('No live session on the clinic server'), `live panel: ${none}`);
    check(await page.locator('#instruction-form').isHidden(), 'no instruction box on the clinic');
    check(await page.locator('#message').isHidden(), 'an error message is shown');
    await page.screenshot({ path: artifact('clinic.png'), fullPage: false });
    check(errors.length === 0, `page errors: ${errors.join('; ')}`);
    await context.close();
  } finally {
    await browser.close();
    if (clinic) await stopProcess(clinic);
    rmSync(dir, { recursive: true, force: true });
  }
});
