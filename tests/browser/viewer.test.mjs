// The viewer in headless chromium against `armtrack serve --emulate`: it loads without errors,
// the arm moves, the rendered arm (three.js scene graph) matches the pose stream on the wire,
// a screenshot is saved; requests without the token and WebSockets from a foreign origin are
// refused.
import { armtrackExe, artifact, check, launchBrowser, rawStatus, runTest, startProcess, stopProcess } from './lib/browser.mjs';
import { mkdtempSync, rmSync } from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';

const TOKEN = 'browser-test-token-0123456789abcdef';


function freePort() {
  return new Promise((resolve) => {
    const srv = net.createServer();
    srv.listen(0, '127.0.0.1', () => { const p = srv.address().port; srv.close(() => resolve(p)); });
  });
}

await runTest('viewer follows the stream', async () => {
  const rec = mkdtempSync(path.join(os.tmpdir(), 'armtrack-browser-'));
  const freeP = await freePort();
  // The therapist page below is served from http://127.0.0.1:P and opens the stream of the
  // "remote" server ws://localhost:P — another origin, admitted by --allow-origin only.
  const { proc, match } = await startProcess(armtrackExe,
      ['serve', '--emulate', '--http-port', String(freeP), '--token', TOKEN, '--record-dir', rec,
       '--allow-origin', `http://127.0.0.1:${freeP}`, '--seconds', '240'],
      /viewer: (http:\/\/127\.0\.0\.1:(\d+)\/\?token=\S+)/);
  const url = match[1];
  const port = Number(match[2]);
  const browser = await launchBrowser();
  try {
    // Security: no token → 401; a WebSocket from another origin → 403, even with the token.
    const plain = await fetch(`http://127.0.0.1:${port}/`);
    check(plain.status === 401, `request without token answered ${plain.status}`);
    const wrong = await fetch(`http://127.0.0.1:${port}/viewer.js?token=nope`);
    check(wrong.status === 401, `request with a wrong token answered ${wrong.status}`);
    const upgrade = (origin, tok) => `GET /stream${tok ? '?token=' + tok : ''} HTTP/1.1\r\nHost: 127.0.0.1:${port}\r\n` +
        `Upgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Version: 13\r\n` +
        `Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nOrigin: ${origin}\r\n\r\n`;
    check(await rawStatus(port, upgrade('http://evil.example', TOKEN)) === 403, 'foreign origin accepted');
    check(await rawStatus(port, upgrade(`http://127.0.0.1:${port}`, '')) === 401, 'stream without token accepted');
    check(await rawStatus(port, upgrade(`http://127.0.0.1:${port}`, TOKEN)) === 101, 'own origin refused');

    const page = await browser.newPage({ viewport: { width: 1400, height: 860 } });
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    const wire = new Map();  // seq → pose message, as the page received it
    page.on('websocket', (ws) => ws.on('framereceived', (f) => {
      try { const m = JSON.parse(f.payload); if (m.type === 'pose') wire.set(m.seq, m); } catch { /* binary */ }
    }));
    await page.goto(url);
    check(!(await page.evaluate(() => location.search.includes('token'))), 'token left in the address bar');
    await page.waitForFunction(() => window.armtrack && window.armtrack.frames > 50, null, { timeout: 30000 });
    const first = await page.evaluate(() => window.armtrack.rendered);
    // The session starts with 5 s still; then the elbow bends: wait until the hook has moved 10 cm.
    await page.waitForFunction((h0) => {
      const r = window.armtrack.rendered;
      return r && Math.hypot(r.hook[0] - h0[0], r.hook[1] - h0[1], r.hook[2] - h0[2]) > 0.10;
    }, first.hook, { timeout: 60000, polling: 200 });
    // The rendered arm equals the streamed pose it shows (same seq), to 1 mm.
    for (let i = 0; i < 5; i++) {
      const r = await page.evaluate(() => window.armtrack.rendered);
      const m = wire.get(r.seq);
      check(m, `seq ${r.seq} not seen on the wire`);
      for (const [name, got, want] of [['hook', r.hook, m.joints.hook], ['elbow', r.elbow, m.joints.elbow]]) {
        const d = Math.hypot(got[0] - want[0], got[1] - want[1], got[2] - want[2]);
        check(d < 1e-3, `${name} rendered ${got} vs streamed ${want} (seq ${r.seq}, ${d} m)`);
      }
      await page.waitForTimeout(300);
    }
    const st = await page.evaluate(() => ({ frames: window.armtrack.frames, gaps: window.armtrack.seqGaps,
                                            status: document.getElementById('st-conn').textContent,
                                            rate: document.getElementById('st-rate').textContent }));
    // A busy browser may lose a frame (the server drops for a client that lags); not many.
    check(st.gaps <= st.frames / 100, `sequence gaps in the page: ${st.gaps} in ${st.frames} frames`);
    check(st.status.startsWith('connected'), `status shows ${st.status}`);
    check(/^\d+\.\d Hz$/.test(st.rate) && parseFloat(st.rate) > 50, `rate shows ${st.rate}`);
    // For the screenshot, a pose that shows the arm: the hook raised in front (reach blocks).
    await page.waitForFunction(() => {
      const r = window.armtrack.rendered;
      return r && r.hook[2] > -0.3 && r.hook[1] > 0.2;
    }, null, { timeout: 90000, polling: 100 }).catch(() => console.log('no raised-arm pose seen; screenshot as is'));
    await page.screenshot({ path: artifact('viewer.png') });
    console.log(`screenshot: ${artifact('viewer.png')} (${st.frames} frames)`);
    check(errors.length === 0, `page errors: ${errors.join('; ')}`);

    // Therapist view: a page connects read-only to a "remote" server (another origin).
    const therapist = await browser.newPage({ viewport: { width: 1200, height: 800 } });
    await therapist.goto(`http://127.0.0.1:${port}/?token=${TOKEN}&server=` +
                         encodeURIComponent(`ws://localhost:${port}/stream`));
    await therapist.waitForFunction(() => window.armtrack && window.armtrack.frames > 20, null, { timeout: 20000 });
    const badge = await therapist.evaluate(() => document.getElementById('mode-badge').textContent);
    check(badge.includes('read-only'), `therapist badge shows ${badge}`);
    await therapist.screenshot({ path: artifact('viewer-therapist.png') });
  } finally {
    await browser.close();
    const code = await stopProcess(proc);
    rmSync(rec, { recursive: true, force: true });
    check(code === 0, `armtrack serve exited with ${code}`);
  }
});
