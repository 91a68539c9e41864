// Shared helpers for the browser tests: launch Debian's chromium headless through playwright-core
// (never a downloaded browser), run a command in the background, wait for a line of its output.
import { chromium } from 'playwright-core';
import { spawn } from 'node:child_process';
import { mkdirSync } from 'node:fs';
import net from 'node:net';
import path from 'node:path';

export const armtrackExe = process.env.ARMTRACK_EXE || 'build/bin/armtrack';
export const artifactsDir = process.env.ARMTRACK_ARTIFACTS || 'build/test-artifacts';
mkdirSync(artifactsDir, { recursive: true });

export function artifact(name) { return path.join(artifactsDir, name); }

export async function launchBrowser() {
  return chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
           '--disable-background-networking', '--disable-component-update', '--disable-sync',
           '--use-gl=swiftshader', '--enable-unsafe-swiftshader'],
  });
}

/// Starts a process; resolves with {proc, match} once a line of stdout/stderr matches `pattern`.
export function startProcess(cmd, args, pattern, timeoutMs = 30000) {
  return new Promise((resolve, reject) => {
    const proc = spawn(cmd, args, { stdio: ['ignore', 'pipe', 'pipe'] });
    let buffered = '';
    const timer = setTimeout(() => {
      proc.kill('SIGKILL');
      reject(new Error(`timed out waiting for ${pattern} from ${cmd}; output so far:\n${buffered}`));
    }, timeoutMs);
    const onData = (chunk) => {
      buffered += chunk.toString();
      const m = buffered.match(pattern);
      if (m) { clearTimeout(timer); resolve({ proc, match: m, output: () => buffered }); }
    };
    proc.stdout.on('data', onData);
    proc.stderr.on('data', onData);
    proc.on('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`${cmd} exited with ${code} before printing ${pattern}:\n${buffered}`));
    });
  });
}

/// Stops a process started by startProcess with SIGINT and waits for it (SIGKILL after 5 s).
export function stopProcess(proc) {
  return new Promise((resolve) => {
    if (proc.exitCode !== null) return resolve(proc.exitCode);
    const timer = setTimeout(() => proc.kill('SIGKILL'), 5000);
    proc.removeAllListeners('exit');
    proc.on('exit', (code) => { clearTimeout(timer); resolve(code); });
    proc.kill('SIGINT');
  });
}

/// Minimal assertion helpers: a failed check throws, which makes the test exit non-zero.
export function check(cond, message) { if (!cond) throw new Error('check failed: ' + message); }

/// Runs an async test body; prints one result line and sets the exit code.
export async function runTest(name, body) {
  try {
    await body();
    console.log(`PASS ${name}`);
  } catch (e) {
    console.error(`FAIL ${name}: ${e.stack || e}`);
    process.exitCode = 1;
  }
}

/// Raw HTTP exchange on 127.0.0.1 (so that Upgrade/Origin headers can be set); resolves with the
/// status code.
export function rawStatus(port, request) {
  return new Promise((resolve, reject) => {
    const s = net.connect(port, '127.0.0.1', () => s.write(request));
    let data = '';
    s.on('data', (d) => { data += d; if (data.includes('\r\n')) { s.destroy(); resolve(Number(data.split(' ')[1])); } });
    s.on('error', reject);
    setTimeout(() => { s.destroy(); reject(new Error('no answer')); }, 5000);
  });
}
