// support.mjs: what the viewer's node tests share: starting `sinew serve` on a free port, a
// WebSocket client that queues messages, waiting with a deadline, reading .sto files.
import { spawn } from 'node:child_process';
import { readFileSync } from 'node:fs';
import WebSocket from 'ws';

export const SINEW = process.env.SINEW || new URL('../../build/bin/sinew', import.meta.url).pathname;

/** Starts `sinew serve ARGS --port 0` and resolves once it prints its address. */
export function startServer(args, { timeoutMs = 60000 } = {}) {
  return new Promise((resolve, reject) => {
    const proc = spawn(SINEW, ['serve', ...args, '--port', '0'], { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '', err = '';
    const timer = setTimeout(() => { proc.kill(); reject(new Error(`sinew serve did not start: ${err}`)); }, timeoutMs);
    proc.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/at (http:\/\/[^ ]+\/)/);
      if (m) {
        clearTimeout(timer);
        const url = m[1];
        resolve({ proc, url, port: +new URL(url).port, stderr: () => err, stop: () => stopServer(proc) });
      }
    });
    proc.stderr.on('data', (d) => { err += d; });
    proc.on('exit', (code) => { clearTimeout(timer); reject(new Error(`sinew serve exited with ${code}: ${err}`)); });
  });
}

function stopServer(proc) {
  return new Promise((resolve) => {
    if (proc.exitCode !== null) return resolve(proc.exitCode);
    proc.removeAllListeners('exit');
    proc.on('exit', (code) => resolve(code));
    proc.kill('SIGTERM');
  });
}

/** Runs `sinew ARGS` to completion: { code, stdout, stderr }. */
export function runSinew(args) {
  return new Promise((resolve) => {
    const proc = spawn(SINEW, args, { stdio: ['ignore', 'pipe', 'pipe'] });
    let stdout = '', stderr = '';
    proc.stdout.on('data', (d) => { stdout += d; });
    proc.stderr.on('data', (d) => { stderr += d; });
    proc.on('exit', (code) => resolve({ code, stdout, stderr }));
  });
}

/** A WebSocket client keeping every message it receives. */
export async function connect(url) {
  const ws = new WebSocket(url.replace('http://', 'ws://') + 'ws');
  const client = { ws, messages: [], send: (o) => ws.send(typeof o === 'string' ? o : JSON.stringify(o)) };
  ws.on('message', (data) => {
    const m = JSON.parse(data.toString());
    client.messages.push(m);
    // frames are flow-controlled: acknowledge each, as the page does (unless told not to)
    if (m.type === 'frame' && !client.paused && ws.readyState === WebSocket.OPEN) ws.send('{"type":"ack"}');
  });
  await new Promise((resolve, reject) => { ws.once('open', resolve); ws.once('error', reject); });
  /** Resolves with the first message from index `from` on that satisfies pred. */
  client.waitFor = (pred, { from = 0, timeoutMs = 10000 } = {}) => waitUntil(() => client.messages.slice(from).find(pred), timeoutMs);
  client.count = (type) => client.messages.filter((m) => m.type === type).length;
  return client;
}

export async function waitUntil(fn, timeoutMs = 10000, what = 'condition') {
  const t0 = Date.now();
  for (;;) {
    const v = fn();
    if (v) return v;
    if (Date.now() - t0 > timeoutMs) throw new Error(`timed out waiting for ${what}`);
    await new Promise((r) => setTimeout(r, 10));
  }
}

/** A .sto file: { labels, time, rows, inDegrees }. */
export function readSto(path) {
  const lines = readFileSync(path, 'utf8').split('\n');
  const end = lines.findIndex((l) => l.trim() === 'endheader');
  const inDegrees = lines.slice(0, end).some((l) => /inDegrees\s*=\s*yes/i.test(l));
  const labels = lines[end + 1].trim().split(/\t/).slice(1);
  const time = [], rows = [];
  for (const l of lines.slice(end + 2)) {
    if (!l.trim()) continue;
    const v = l.trim().split(/\s+/).map(Number);
    time.push(v[0]);
    rows.push(v.slice(1));
  }
  return { labels, time, rows, inDegrees };
}

/** Linear interpolation of a column of a .sto at time t. */
export function stoAt(sto, column, t) {
  const c = sto.labels.indexOf(column);
  if (c < 0) throw new Error(`no column ${column}`);
  const { time, rows } = sto;
  if (t <= time[0]) return rows[0][c];
  for (let k = 1; k < time.length; ++k) {
    if (t <= time[k]) {
      const w = (t - time[k - 1]) / (time[k] - time[k - 1]);
      return (1 - w) * rows[k - 1][c] + w * rows[k][c];
    }
  }
  return rows[rows.length - 1][c];
}
