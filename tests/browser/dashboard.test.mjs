// The therapist dashboard in headless chromium against `armtrack demo --patient` (issue 14's
// browser target): a patient and a therapist token in a temporary store, three simulated sessions
// re-scored into it (`armtrack simulate` + `armtrack train --patient`); the therapist opens
// /dashboard.html?token=… and sees the progress charts over those three sessions, a session's
// trials, writes a note, sends an instruction that appears in the patient's page, and prescribes
// a plan in the editor that the next `demo --patient` plays; a patient token gets 403 on the
// dashboard and its API, no token 401. Screenshots go to the artefacts.
import { spawnSync } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { armtrackExe, artifact, check, launchBrowser, runTest, startProcess, stopProcess } from './lib/browser.mjs';

const SESSION_TOKEN = 'browser-dashboard-session-0123456789';
const PATIENT = 'P-DASH';

function armtrack(args) {
  const r = spawnSync(armtrackExe, args, { encoding: 'utf8' });
  check(r.status === 0, `armtrack ${args.join(' ')} exited ${r.status}: ${r.stderr}${r.stdout}`);
  return r.stdout;
}

/// A demo of the patient with the store: resolves with the process, its port and its output.
async function demo(dir, db, extra = []) {
  const { proc, match, output } = await startProcess(armtrackExe,
      ['demo', '--patient', PATIENT, '--db', db, '--http-port', '0', '--token', SESSION_TOKEN,
       '--record-dir', path.join(dir, 'rec'), '--seconds', '240', ...extra],
      /viewer: http:\/\/127\.0\.0\.1:(\d+)\/\?token=\S+[\s\S]*recording \S+/, 90000);
  return { proc, port: Number(match[1]), output };
}

await runTest('therapist dashboard: progress, plan for the next session, roles', async () => {
  const dir = mkdtempSync(path.join(os.tmpdir(), 'armtrack-dashboard-'));
  const db = path.join(dir, 'armtrack.db');
  let proc = null;
  const browser = await launchBrowser();
  try {
    armtrack(['patient', 'add', PATIENT, '--side', 'left', '--db', db]);
    const therapist = armtrack(['token', 'add', '--role', 'therapist', '--label', 'dr-test', '--db', db]).trim();
    const patientToken = armtrack(['token', 'add', '--role', 'patient', '--label', 'home-dash',
                                   '--patient', PATIENT, '--db', db]).trim();
    check(/^[0-9a-f]{48}$/.test(therapist), `token: ${therapist}`);
    check(!armtrack(['token', 'list', '--db', db]).includes(therapist), 'token list shows a token');

    // Three simulated sessions, each re-scored into the store as the patient's.
    const t0 = Date.now();
    const stored = [];
    for (const seed of [3, 4, 5]) {
      const sim = path.join(dir, `sim${seed}`);
      armtrack(['simulate', '--scenario', 'training-session', '--seed', String(seed), '--output', sim]);
      const r = spawnSync(armtrackExe, ['train', '--input', path.join(sim, 'imu.csv'), '--config', path.join(sim, 'arm.json'),
        '--plan', path.join(sim, 'plan.json'), '--output', path.join(sim, 'trials.csv'), '--patient', PATIENT, '--db', db],
      { encoding: 'utf8' });
      check(r.status === 0, `train: ${r.stderr}`);
      stored.push(Number(r.stderr.match(/session (\d+) stored/)[1]));
    }
    console.log(`three sessions ${stored.join(', ')} simulated and stored in ${((Date.now() - t0) / 1000).toFixed(1)} s`);

    let d = await demo(dir, db);
    proc = d.proc;
    const base = `http://127.0.0.1:${d.port}`;

    // Roles: no token 401, the patient's tokens 403 on the page, its script and the API.
    check((await fetch(`${base}/dashboard.html`)).status === 401, 'dashboard without a token');
    for (const t of [patientToken, SESSION_TOKEN]) {
      const r = await fetch(`${base}/dashboard.html?token=${t}`);
      check(r.status === 403, `dashboard with a patient token: ${r.status}`);
      check((await r.text()).includes('This page is for therapists'), 'a readable 403 page');
      check((await fetch(`${base}/dashboard.js`, { headers: { Authorization: `Bearer ${t}` } })).status === 403, 'dashboard.js');
      check((await fetch(`${base}/api/clinic/patients`, { headers: { Authorization: `Bearer ${t}` } })).status === 403, 'clinic API');
    }
    check((await fetch(`${base}/?token=${patientToken}`)).status === 200, "the patient's own page");

    const page = await browser.newPage({ viewport: { width: 1440, height: 1000 } });
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    await page.goto(`${base}/dashboard.html?token=${therapist}`);
    await page.waitForFunction(() => window.dashboard && window.dashboard.ready, null, { timeout: 20000 });
    check(!(await page.url()).includes(therapist), 'the token stays in the address bar');
    check((await page.locator('#who').textContent()).includes('dr-test'), 'signed-in label');

    // Progress: every chart has the three stored sessions on its x axis (the running demo may
    // add a fourth once a trial ends), the level series among its series.
    await page.waitForSelector('#charts .chart canvas');
    const charts = await page.evaluate(() => window.dashboard.charts.map((u) => ({
      title: u.root.querySelector('.u-title').textContent, n: u.data[0].length,
      series: u.series.map((s) => s.label), levels: u.data[u.data.length - 1],
    })));
    console.log('charts: ' + charts.map((c) => `${c.title} [${c.n} sessions: ${c.series.slice(1).join(', ')}]`).join('; '));
    check(charts.length >= 4, `${charts.length} charts`);
    const sessionsInCharts = await page.evaluate(() => [...new Set(window.dashboard.progress.rows.map((r) => r.session))]);
    for (const id of stored) check(sessionsInCharts.includes(id), `session ${id} not in the progress: ${sessionsInCharts}`);
    for (const c of charts) {
      check(c.n >= 3, `${c.title}: ${c.n} sessions`);
      check(c.series.includes('level') && c.levels.slice(0, 3).every((l) => l >= 1 && l <= 5), `${c.title} level: ${c.levels}`);
    }
    const success = charts.find((c) => c.title.startsWith('Success'));
    check(success, 'no success chart');

    // A session's trials.
    await page.click(`#sessions tr[data-session="${stored[0]}"] button`);
    await page.waitForSelector('tr.trials-row table.trials tbody tr');
    const trialRows = await page.locator('tr.trials-row table.trials tbody tr').count();
    const expected = await page.evaluate((id) => window.dashboard.sessions.find((s) => s.id === id).trials, stored[0]);
    check(expected > 0 && trialRows === expected, `session ${stored[0]} shows ${trialRows} of ${expected} trials`);
    check(await page.locator(`#sessions tr[data-session="${stored[0]}"] a`).getAttribute('href') ===
          `/replay.html?session=${stored[0]}`, 'replay link');

    // A note.
    await page.fill('#note-text', 'Elbow range better than last week.');
    await page.click('#note-form button[type=submit]');
    await page.waitForFunction(() => document.getElementById('notes').textContent.includes('Elbow range better'));

    // Live: the panel follows the demo; an instruction reaches the patient's page.
    await page.waitForSelector('#live:not([hidden])');
    await page.waitForFunction(() => document.getElementById('live-state').textContent !== '—', null, { timeout: 30000 });
    const patientPage = await browser.newPage({ viewport: { width: 1200, height: 800 } });
    await patientPage.goto(`${base}/?token=${patientToken}`);
    await patientPage.waitForFunction(() => window.armtrack && window.armtrack.frames > 5, null, { timeout: 60000 });
    await page.fill('#instruction-text', 'Keep the elbow close to the body, please.');
    await page.click('#instruction-form button[type=submit]');
    await page.waitForFunction(() => document.getElementById('instruction-result').textContent.startsWith('Sent'));
    await patientPage.waitForSelector('#therapist-message:not([hidden])', { timeout: 15000 });
    const banner = await patientPage.locator('#therapist-message').textContent();
    check(banner.includes('Keep the elbow close to the body, please.') && banner.includes('dr-test'), `banner: ${banner}`);
    await patientPage.screenshot({ path: artifact('dashboard-patient-instruction.png') });

    // The plan editor: two exercises, then prescribe.
    await page.click('#plan-from-default');
    while (await page.locator('#plan-rows button').count() > 0) await page.locator('#plan-rows button').first().click();
    await page.click('#plan-add');
    await page.click('#plan-add');
    const rows = page.locator('#plan-rows tr');
    await rows.nth(0).locator('select').selectOption('reach');
    await rows.nth(0).locator('input').nth(0).fill('2');
    await rows.nth(0).locator('input').nth(1).fill('4');
    await rows.nth(1).locator('select').selectOption('open_to_width');
    await page.locator('#plan-rows tr').nth(1).locator('input').nth(0).fill('3');
    await page.locator('#plan-rows tr').nth(1).locator('input').nth(1).fill('2');
    // A level the parser refuses first: the page says why and nothing is stored.
    await page.locator('#plan-rows tr').nth(1).locator('input').nth(0).fill('9');
    await page.click('#plan-save');
    await page.waitForFunction(() => document.getElementById('plan-result').textContent.startsWith('Not saved'));
    const refusal = await page.locator('#plan-result').textContent();
    check(refusal.includes('level'), `refusal: ${refusal}`);
    await page.locator('#plan-rows tr').nth(1).locator('input').nth(0).fill('3');
    await page.click('#plan-save');
    await page.waitForFunction(() => document.getElementById('plan-result').textContent.startsWith('Prescribed'));
    await page.waitForTimeout(300);
    await page.screenshot({ path: artifact('dashboard.png'), fullPage: true });
    const status = await page.locator('#plan-status').textContent();
    check(status.includes('dr-test'), `plan status: ${status}`);
    // The refused plan's 400 is the one failed request chromium reports.
    const unexpected = errors.filter((e) => !/status of 400/.test(e));
    check(unexpected.length === 0 && errors.length <= 1, `page errors: ${errors.join('; ')}`);

    // The next demo of the patient plays that plan and says so.
    check(await stopProcess(proc) === 0, 'first demo exit');
    proc = null;
    d = await demo(dir, db);
    proc = d.proc;
    const startLine = d.output().match(/recording \S+, (plan \d+ prescribed by dr-test[^\n]*)/);
    check(startLine, `start line does not name the plan:\n${d.output()}`);
    const auth = { headers: { Authorization: `Bearer ${SESSION_TOKEN}` } };
    const playing = await (await fetch(`http://127.0.0.1:${d.port}/api/trials`, auth)).json();
    const want = [['reach', 2, 4], ['open_to_width', 3, 2]];
    const got = playing.plan.exercises.map((e) => [e.exercise, e.level, e.repetitions]);
    check(JSON.stringify(got) === JSON.stringify(want), `the demo plays ${JSON.stringify(got)}`);
    const therapistAuth = { headers: { Authorization: `Bearer ${therapist}` } };
    const clinic = `http://127.0.0.1:${d.port}/api/clinic/patients/${PATIENT}`;
    const sessions = (await (await fetch(`${clinic}/sessions`, therapistAuth)).json()).sessions;
    const newest = sessions[sessions.length - 1];
    check(JSON.stringify(newest.plan.exercises.map((e) => [e.exercise, e.level, e.repetitions])) === JSON.stringify(want),
          `stored session ${newest.id} plan ${JSON.stringify(newest.plan)}`);
    const plan = await (await fetch(`${clinic}/plan`, therapistAuth)).json();
    check(plan.pending === null, `the plan is still pending: ${JSON.stringify(plan.pending)}`);
    console.log(`${startLine[1]}; session ${newest.id} plays ${JSON.stringify(got)}`);
    check(await stopProcess(proc) === 0, 'second demo exit');
    proc = null;

    // Every read is in the audit log, under the therapist's label.
    const sqlite = spawnSync('sqlite3', [db, "SELECT actor_label || ':' || action FROM audit_log"], { encoding: 'utf8' });
    if (sqlite.status === 0) {
      for (const a of ['dr-test:list patients', 'dr-test:read progress', 'dr-test:read trials', 'dr-test:write plan',
                       'dr-test:send instruction'])
        check(sqlite.stdout.includes(a), `audit log lacks ${a}:\n${sqlite.stdout}`);
    } else {
      console.log('sqlite3 not installed: audit log not read here (tests/live/test_clinic_api.cpp checks it)');
    }
  } finally {
    await browser.close();
    if (proc) await stopProcess(proc);
    rmSync(dir, { recursive: true, force: true });
  }
});
