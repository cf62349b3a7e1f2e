// browser.test.mjs: the viewer in headless Chromium (Debian's /usr/bin/chromium through
// puppeteer-core, WebGL by SwiftShader). Replays a reconstruct output of the demo trial, scrubs it
// and checks the drawn pose against the files; poses the model with a slider; pushes the body
// in live mode and checks that it gives way, that the muscles resisting the push activate more,
// and that the posture comes back; the stiffness slider co-contracts. Writes one screenshot per
// mode to results/viewer/.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdirSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import puppeteer from 'puppeteer-core';
import { readSto, runSinew, startServer, stoAt } from './support.mjs';

// committed screenshots by default; CTest writes its own into the build tree
const SHOTS = process.env.SINEW_SCREENSHOTS || new URL('../../results/viewer/', import.meta.url).pathname;
const DEG = Math.PI / 180;
// how soon a pushed posture must be back: within 2 degrees on every arm coordinate
const RECOVERY_SECONDS = 2.0, RECOVERY_DEG = 2.0;

let dir, server, browser, page, poses, activations;

before(async () => {
  // a solution of the demo's first 0.6 s and its reconstruction with feedback: the replay
  // (SINEW_VIEWER_FIXTURE names a folder that already holds solve/ and rec/, to rerun quickly)
  dir = process.env.SINEW_VIEWER_FIXTURE || mkdtempSync(join(tmpdir(), 'sinew-viewer-test-'));
  if (!process.env.SINEW_VIEWER_FIXTURE) {
    const solve = await runSinew(['solve', 'wholebody', 'demo', '--time', '0,0.6', '--out', join(dir, 'solve'), '--no-progress']);
    assert.equal(solve.code, 0, solve.stderr);
    const rec = await runSinew(['reconstruct', 'wholebody', 'demo', join(dir, 'solve'), '--out', join(dir, 'rec'),
      '--forces', 'recomputed', '--feedback', '10000,200', '--rtol', '1e-4', '--atol', '1e-6']);
    assert.equal(rec.code, 0, rec.stderr);
  }
  poses = readSto(join(dir, 'rec', 'reconstructed.sto'));
  activations = readSto(join(dir, 'solve', 'activations.sto'));
  server = await startServer(['wholebody', 'demo', '--solution', join(dir, 'solve'), '--poses', join(dir, 'rec', 'reconstructed.sto')]);
  browser = await puppeteer.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: ['--use-gl=swiftshader', '--enable-unsafe-swiftshader', '--no-sandbox', '--window-size=1280,800'],
  });
  page = await browser.newPage();
  await page.setViewport({ width: 1280, height: 800 });
  const consoleErrors = [];
  page.on('pageerror', (e) => consoleErrors.push(e.message));
  page.consoleErrors = consoleErrors;
  await page.goto(server.url);
  await page.waitForFunction(() => window.sinew && window.sinew.ready, { timeout: 60000 });
  mkdirSync(SHOTS, { recursive: true });
});

after(async () => {
  if (browser) await browser.close();
  if (server) await server.stop();
  if (dir && !process.env.SINEW_VIEWER_FIXTURE) rmSync(dir, { recursive: true, force: true });
});

const frame = () => page.evaluate(() => window.sinew.frame);
const waitFrame = (pred, arg, timeout = 20000) =>
  page.waitForFunction(pred, { timeout, polling: 20 }, arg).then((h) => h.jsonValue());

async function scrubTo(t) {
  // through the timeline control, as a user drags it
  await page.evaluate((t) => {
    const s = document.getElementById('timeline');
    s.value = t;
    s.dispatchEvent(new Event('input'));
  }, t);
  return waitFrame((t) => { const f = window.sinew.frame; return f.mode === 'replay' && !f.playing && Math.abs(f.t - t) < 1e-6 ? f : null; }, t);
}

test('the page loads the model and replays it', async () => {
  const model = await page.evaluate(() => window.sinew.model);
  assert.equal(model.name, 'wholebody');
  assert.equal(model.muscles.length, 300);
  assert.deepEqual(model.modes, ['replay', 'pose', 'live']);
  const f = await frame();
  assert.equal(f.mode, 'replay');
  assert.equal(f.act.length, 300);
  assert.deepEqual(page.consoleErrors, []);
});

test('a scrubbed replay shows the pose and activations of the solution files', async () => {
  const coords = (await page.evaluate(() => window.sinew.model)).coordinates.map((c) => c.name);
  const muscles = (await page.evaluate(() => window.sinew.model)).muscles.map((m) => m.name);
  const hands = [];
  for (const t of [0.1, 0.3, 0.55]) {
    const f = await scrubTo(t);
    coords.forEach((name, j) => {
      const want = stoAt(poses, name, t);
      assert.ok(Math.abs(f.q[j] - want) <= 1e-4 + 1e-3 * Math.abs(want), `${name} at ${t} s: shown ${f.q[j]}, file ${want}`);
    });
    muscles.forEach((name, i) => {
      const want = stoAt(activations, name, t);
      assert.ok(Math.abs(f.act[i] - want) <= 1e-4 + 1e-3 * want, `${name} activation at ${t} s: shown ${f.act[i]}, file ${want}`);
    });
    // what is drawn is that pose: segment origins in the scene graph
    const drawn = await page.evaluate(() => {
      window.sinew.render();
      return ['pelvis', 'carpus_r', 'skull', 'calcaneus_l'].map((n) => window.sinew.segmentPosition(n));
    });
    const names = f && (await page.evaluate(() => window.sinew.model.segments.map((s) => s.name)));
    ['pelvis', 'carpus_r', 'skull', 'calcaneus_l'].forEach((n, k) => {
      const s = names.indexOf(n);
      for (let d = 0; d < 3; ++d) assert.ok(Math.abs(drawn[k][d] - f.seg[7 * s + d]) < 1e-4, `${n} drawn where the frame says`);
    });
    hands.push(drawn[1]);
    if (t === 0.3) await page.screenshot({ path: join(SHOTS, 'replay.png') });
  }
  const moved = Math.hypot(...hands[2].map((v, d) => v - hands[0][d]));
  assert.ok(moved > 0.005, `the right hand moves between 0.1 s and 0.55 s (${moved} m)`);
  // play from the scrubbed time: the shown time advances (the clock's rate is session_test's)
  await scrubTo(0.1);
  await page.evaluate(() => { window.sinew.send({ type: 'speed', value: 0.25 }); window.sinew.send({ type: 'play' }); });
  const a = await waitFrame(() => { const f = window.sinew.frame; return f.playing ? f : null; });
  const b = await waitFrame((t) => { const f = window.sinew.frame; return f.t > t + 0.02 ? f : null; }, a.t);
  assert.ok(b.t > a.t && b.speed === 0.25);
  await page.evaluate(() => window.sinew.send({ type: 'pause' }));
});

test('a pose slider moves the joint and the server recomputes the muscle paths', async () => {
  const model = await page.evaluate(() => window.sinew.model);
  const j = model.coordinates.findIndex((c) => c.name === 'elbow_flexion_r');
  const biceps = model.muscles.findIndex((m) => /biceps_brachii_long_r/.test(m.name));
  assert.ok(j >= 0 && biceps >= 0);
  await page.click('#toggle-pose');
  await page.evaluate(() => window.sinew.send({ type: 'mode', mode: 'pose' }));
  const before = await waitFrame(() => (window.sinew.frame.mode === 'pose' ? window.sinew.frame : null));
  await page.evaluate(() => {
    const label = [...document.querySelectorAll('#sliders label')].find((l) => l.dataset.name === 'elbow_flexion_r');
    const s = label.querySelector('input');
    s.value = 90;
    s.dispatchEvent(new Event('input'));
  });
  const f = await waitFrame((j) => { const f = window.sinew.frame; return f.mode === 'pose' && Math.abs(f.q[j] - Math.PI / 2) < 1e-4 ? f : null; }, j);
  assert.ok(f.len[biceps] < before.len[biceps] - 0.01, `biceps shortens (${before.len[biceps]} -> ${f.len[biceps]} m)`);
  // the muscle's moment arms at this pose, on request
  await page.evaluate((name) => {
    window.sinew.select('muscle', window.sinew.model.muscles.findIndex((m) => m.name === name));
  }, model.muscles[biceps].name);
  const reply = await waitFrame(() => {
    const text = document.getElementById('selected').textContent;
    return text.includes('moment arms') ? text : null;
  });
  assert.match(reply, /moment arms: .*elbow_flexion_r/);
  await page.screenshot({ path: join(SHOTS, 'pose.png') });
});

test('live mode: a push on the hand deflects the arm, resisting muscles activate, the posture recovers', async () => {
  await page.evaluate(() => { window.sinew.select(null); window.sinew.send({ type: 'reset_pose' }); window.sinew.send({ type: 'mode', mode: 'live' }); });
  await waitFrame(() => { const f = window.sinew.frame; return f.mode === 'live' && f.t > 1.0 ? f : null; }, undefined, 60000);
  const model = await page.evaluate(() => window.sinew.model);
  const s = model.segments.findIndex((x) => x.name === 'carpus_r');
  const arm = model.coordinates.map((c, j) => [c, j]).filter(([c]) => /(shoulder|elbow|wrist|pro_sup|forearm).*_r$/.test(c.name)).map(([, j]) => j);
  assert.ok(arm.length >= 3);
  const rest = await frame();
  const p0 = rest.seg.slice(7 * s, 7 * s + 3);
  // push the wrist 8 cm forward (+X) through the cursor spring, for 1 s of simulated time
  const target = [p0[0] + 0.08, p0[1], p0[2]];
  await page.evaluate((target) => window.sinew.send({ type: 'push', segment: 'carpus_r', point: [0, 0, 0], target }), target);
  const t0 = rest.t;
  const pushed = await waitFrame((t0) => { const f = window.sinew.frame; return f.pushing && f.t > t0 + 1.0 ? f : null; }, t0, 60000);
  const p1 = pushed.seg.slice(7 * s, 7 * s + 3);
  const moved = p1[0] - p0[0];
  assert.ok(moved > 0.01, `the wrist gives way forward (${moved} m)`);
  assert.ok(pushed.resisting.length > 0, 'some muscles resist the push');
  const mean = (f) => pushed.resisting.reduce((sum, i) => sum + f.act[i], 0) / pushed.resisting.length;
  assert.ok(mean(pushed) > mean(rest) + 0.005 && mean(pushed) > 1.5 * mean(rest),
    `resisting muscles activate more (${mean(rest)} -> ${mean(pushed)})`);
  await page.evaluate(() => window.sinew.setView('side'));
  await new Promise((r) => setTimeout(r, 500));
  await page.screenshot({ path: join(SHOTS, 'live.png') });
  await page.evaluate(() => window.sinew.setView('front'));
  // released: back within RECOVERY_DEG on every arm coordinate in RECOVERY_SECONDS, judged on
  // every frame the page receives (polling from here is slower than the simulation)
  await page.evaluate((arm) => window.sinew.watch(arm), arm);
  await page.evaluate(() => window.sinew.send({ type: 'release' }));
  const done = await waitFrame((span) => {
    const log = window.sinew.watchLog;
    const k = log.findIndex((r) => !r[1]);
    return k >= 0 && log[log.length - 1][0] > log[k][0] + span ? log : null;
  }, RECOVERY_SECONDS + 0.5, 60000);
  const released = done.findIndex((r) => !r[1]);
  const back = done.slice(released).find((r) => r[2] < RECOVERY_DEG * DEG);
  assert.ok(back, `the posture comes back within ${RECOVERY_DEG} degrees`);
  assert.ok(back[0] - done[released][0] < RECOVERY_SECONDS,
    `posture back in ${back[0] - done[released][0]} s (released at ${done[released][0]} s)`);
  const last = await frame();
  assert.ok(last.rtf > 0, 'the page is told the real-time factor');
  // the stiffness slider: the impedance problem co-contracts, the torques (so the pose) unchanged
  await page.evaluate(() => { const s = document.getElementById('stiffness'); s.value = '3'; s.dispatchEvent(new Event('input')); });
  const stiff = await waitFrame((t) => { const f = window.sinew.frame; return f.stiffness === 3 && f.t > t + 0.3 ? f : null; }, last.t, 60000);
  const sum = (f) => f.act.reduce((a, b) => a + b, 0);
  assert.ok(sum(stiff) > 1.2 * sum(last), `more activation at stiffness 3 (${sum(last)} -> ${sum(stiff)})`);
  assert.ok(stiff.stiffness_reached > 0.5, `the muscles reach the stiffness asked for (${stiff.stiffness_reached})`);
  const reached = await page.evaluate(() => document.getElementById('stiffness-reached').textContent);
  assert.match(reached, /muscles reach \d+ % of the stiffness asked for/);
  assert.equal(stiff.self_contacts, 0, 'no segment presses on another at rest');
  await page.evaluate(() => { const s = document.getElementById('stiffness'); s.value = '1'; s.dispatchEvent(new Event('input')); });
});

test('live mode standing: the body stands on the floor, the help it needs is shown', async () => {
  await page.evaluate(() => window.sinew.send({ type: 'support', mode: 'standing' }));
  const f = await waitFrame(() => { const f = window.sinew.frame; return f.support === 'standing' && f.t > 1.0 ? f : null; }, undefined, 60000);
  const model = await page.evaluate(() => window.sinew.model);
  const ty = model.coordinates.findIndex((c) => c.name === 'pelvis_ty');
  assert.ok(f.loads.length >= 6 * 2, 'contact loads on both feet');
  const up = f.loads.filter((_, k) => k % 6 === 4).reduce((a, b) => a + b, 0);
  assert.ok(up > 500 && up < 900, `the floor carries the body (${up} N)`);
  assert.ok(Math.abs(f.q[ty] - f.q_ref[ty]) < 0.05, `still standing (pelvis ${f.q[ty] - f.q_ref[ty]} m from its height)`);
  assert.ok(f.help_share >= 0 && f.help_share < 1);
  const text = await page.evaluate(() => document.getElementById('help').textContent);
  assert.match(text, /non-muscle help: reserves \d.*balance help on the root \d+ N/);
  assert.equal(await page.evaluate(() => document.getElementById('support').value), 'standing', 'the support menu shows the mode');
  await page.screenshot({ path: join(SHOTS, 'standing.png') });
});
