// server.test.mjs: `sinew serve` as a client sees it: bad messages, two clients, a client that
// vanishes mid-stream, a port in use, a solution folder for another model.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, writeFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { connect, runSinew, startServer, waitUntil } from './support.mjs';

const MODEL = 'arm2_6m';

test('malformed and unknown messages get an error and the stream goes on', async () => {
  const server = await startServer([MODEL]);
  try {
    const c = await connect(server.url);
    const model = await c.waitFor((m) => m.type === 'model');
    assert.equal(model.name, 'arm2_6m');
    await c.waitFor((m) => m.type === 'frame');
    const bad = ['this is not json', '[1, 2]', '{"no": "type"}', '{"type": "fly"}',
      '{"type": "seek", "time": 1}', '{"type": "set", "coordinate": "nope", "value": 0}',
      '{"type": "set", "coordinate": "elbow"}', '{"type": "mode", "mode": "dance"}',
      '{"type": "push", "segment": "x", "point": [0, 0, 0], "target": [0, 0, 0]}'];
    const from = c.messages.length;
    for (const b of bad) c.send(b);
    await waitUntil(() => c.messages.slice(from).filter((m) => m.type === 'error').length === bad.length, 10000, 'an error per bad message');
    const errors = c.messages.slice(from).filter((m) => m.type === 'error').map((m) => m.message);
    assert.match(errors[0], /not JSON/);
    assert.match(errors[3], /unknown command 'fly'/);
    assert.match(errors[4], /no replay/);
    assert.match(errors[5], /nope/);
    assert.match(errors[6], /needs a number 'value'/);
    assert.match(errors[7], /unknown mode 'dance'/);
    assert.match(errors[8], /needs live mode/);
    // frames still come, and a good command still works
    const after = c.messages.length;
    await c.waitFor((m) => m.type === 'frame', { from: after });
    const coords = model.coordinates.map((x) => x.name);
    const j = coords.findIndex((n) => !model.coordinates[coords.indexOf(n)].locked);
    const target = 0.5 * (model.coordinates[j].min + model.coordinates[j].max);
    c.send({ type: 'set', coordinate: coords[j], value: target });
    const f = await c.waitFor((m) => m.type === 'frame' && Math.abs(m.q[j] - target) < 1e-4, { from: after });
    assert.equal(f.mode, 'pose');
    c.ws.close();
  } finally {
    await server.stop();
  }
});

test('two clients see the same world; one vanishing mid-stream leaves the other streaming', async () => {
  const server = await startServer([MODEL]);
  try {
    const a = await connect(server.url), b = await connect(server.url);
    await a.waitFor((m) => m.type === 'frame');
    await b.waitFor((m) => m.type === 'frame');
    // a command from one is seen by the other
    const model = b.messages.find((m) => m.type === 'model');
    const j = model.coordinates.findIndex((x) => !x.locked && x.max > x.min);
    const v = model.coordinates[j].min + 0.25 * (model.coordinates[j].max - model.coordinates[j].min);
    a.send({ type: 'set', coordinate: model.coordinates[j].name, value: v });
    await b.waitFor((m) => m.type === 'frame' && Math.abs(m.q[j] - v) < 1e-4);
    // a client that stops acknowledging frames gets no more than two, and holds no one up
    a.paused = true;
    await new Promise((r) => setTimeout(r, 300));
    const held = a.count('frame'), fromB = b.count('frame');
    await new Promise((r) => setTimeout(r, 700));
    assert.ok(a.count('frame') - held <= 2, 'an unacknowledging client gets at most two more frames');
    assert.ok(b.count('frame') - fromB >= 10, 'the other client keeps streaming');
    a.paused = false;
    a.send({ type: 'ack' });
    await a.waitFor((m) => m.type === 'frame', { from: a.messages.length });
    // a drops without a closing handshake while frames are being written to it
    a.ws.terminate();
    const from = b.messages.length;
    await waitUntil(() => b.messages.slice(from).filter((m) => m.type === 'frame').length >= 30, 10000, 'frames after the drop');
    // and a newcomer is served as usual
    const c = await connect(server.url);
    await c.waitFor((m) => m.type === 'model');
    await c.waitFor((m) => m.type === 'frame');
    assert.equal(server.proc.exitCode, null, 'the server is still running');
    b.ws.close();
    c.ws.close();
  } finally {
    await server.stop();
  }
});

test('a port in use is a clear error', async () => {
  const server = await startServer([MODEL]);
  try {
    const r = await runSinew(['serve', MODEL, '--port', String(server.port)]);
    assert.equal(r.code, 1);
    assert.match(r.stderr, new RegExp(`cannot listen on 127\\.0\\.0\\.1:${server.port}`));
    assert.match(r.stderr, /the port is in use.*--port/);
  } finally {
    await server.stop();
  }
});

test('a solution folder for another model names the first mismatched column', async () => {
  const info = JSON.parse((await runSinew(['model', 'info', MODEL, '--json'])).stdout);
  const names = [...info.muscle_names];
  const dir = mkdtempSync(join(tmpdir(), 'sinew-serve-test-'));
  try {
    const sto = (labels) => `activations\nversion=1\nnRows=2\nnColumns=${labels.length + 1}\ninDegrees=no\nendheader\n` +
      `time\t${labels.join('\t')}\n0\t${labels.map(() => 0.1).join('\t')}\n1\t${labels.map(() => 0.2).join('\t')}\n`;
    const wrong = [...names];
    wrong[1] = 'vastus_lateralis_r';
    writeFileSync(join(dir, 'activations.sto'), sto(wrong));
    writeFileSync(join(dir, 'forces.sto'), sto(names));
    const r = await runSinew(['serve', MODEL, '--solution', dir, '--port', '0']);
    assert.equal(r.code, 1);
    assert.match(r.stderr, /activations\.sto: column 3 is 'vastus_lateralis_r'/);
    assert.ok(r.stderr.includes(`'${names[1]}'`), r.stderr);
    // a missing folder is named too
    const missing = await runSinew(['serve', MODEL, '--solution', join(dir, 'nope'), '--port', '0']);
    assert.equal(missing.code, 1);
    assert.match(missing.stderr, /solution folder .*nope' does not exist/);
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});
