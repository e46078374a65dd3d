// End-to-end test of the web page: Debian's headless Chromium, driven by playwright-core, against the
// REAL signmotion server, which scripts/e2e.sh starts on a random port with a temporary data folder
// and names in SIGNMOTION_URL.
//
// Screenshots go to tests/e2e/screenshots/ (gitignored); look at them.

import { after, before, describe, test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const HERE = path.dirname(fileURLToPath(import.meta.url));
const BASE = process.env.SIGNMOTION_URL;
const SHOTS = path.join(HERE, 'screenshots');
const ROOT = path.resolve(HERE, '..', '..');
const SHARED = process.env.SIGNMOTION_SHARED || path.resolve(ROOT, '..', 'shared');
const MOCAP = path.join(SHARED, 'data', 'mocap', 'left_arm_circle_motion.csv');
const POSE_CLIP = path.join(SHARED, 'data', 'pose', 'sign_example_97f.pose');
/** Retargeting is real work on a shared machine: jobs may take a while. */
const JOB_TIMEOUT = Number(process.env.SIGNMOTION_E2E_JOB_TIMEOUT_MS || 240_000);

if (!BASE) throw new Error('SIGNMOTION_URL is not set: run this test through scripts/e2e.sh, which starts the server');

let browser;
let page;
const pageErrors = [];

async function shot(name) {
  const file = path.join(SHOTS, `${name}.png`);
  await page.screenshot({ path: file, fullPage: true });
  return file;
}

/** Non-background pixels of a canvas element's current image (via a screenshot of the element). */
async function canvasPng(selector) {
  return page.locator(selector).screenshot();
}

/**
 * Per frame of a `.pose` v0.2 file, how many of the points the landmarks panel draws were estimated
 * (confidence > 0): the 9 upper-body POSE_LANDMARKS (nose, shoulders, elbows, wrists, hips) and all
 * points of LEFT_HAND_LANDMARKS and RIGHT_HAND_LANDMARKS, person 0. Read here with a DataView,
 * independently of the page's reader. Also returns the frame count and fps.
 */
function visibleLandmarkCounts(buf) {
  const dv = new DataView(buf.buffer, buf.byteOffset, buf.byteLength);
  let p = 10; // f32 version, u16 width, height, depth
  const u16 = () => ((p += 2), dv.getUint16(p - 2, true));
  const str = () => {
    const n = u16();
    p += n;
    return buf.toString('utf8', p - n, p);
  };
  const body = ['NOSE', 'LEFT_SHOULDER', 'RIGHT_SHOULDER', 'LEFT_ELBOW', 'RIGHT_ELBOW', 'LEFT_WRIST', 'RIGHT_WRIST', 'LEFT_HIP', 'RIGHT_HIP'];
  const wanted = [];
  let total = 0;
  let dims = 0;
  for (let c = 0, n = u16(); c < n; c++) {
    const name = str();
    dims = Math.max(dims, str().length - 1);
    const [points, limbs, colours] = [u16(), u16(), u16()];
    const names = Array.from({ length: points }, str);
    p += limbs * 4 + colours * 6;
    names.forEach((pt, k) => {
      if ((name === 'POSE_LANDMARKS' && body.includes(pt)) || name === 'LEFT_HAND_LANDMARKS' || name === 'RIGHT_HAND_LANDMARKS') wanted.push(total + k);
    });
    total += points;
  }
  const fps = dv.getFloat32(p, true);
  const frames = dv.getUint32(p + 4, true);
  const people = dv.getUint16(p + 8, true);
  const conf = p + 10 + frames * people * total * dims * 4;
  const counts = Array.from({ length: frames }, (_, f) => wanted.filter((k) => dv.getFloat32(conf + ((f * people) * total + k) * 4, true) > 0).length);
  return { counts, frames, fps };
}

/**
 * The same clip as a v0.0 file (version 0.0; body: u16 fps, u16 frames, then per frame u16 people
 * and per person i16 id and every point's values with its confidence last), which the service reads
 * and the page's reader does not.
 */
function asVersion0(buf) {
  const dv = new DataView(buf.buffer, buf.byteOffset, buf.byteLength);
  let p = 10;
  const u16 = () => ((p += 2), dv.getUint16(p - 2, true));
  let total = 0;
  let dims = 0;
  for (let c = 0, n = u16(); c < n; c++) {
    const nameLength = u16();
    p += nameLength;
    const formatLength = u16();
    dims = Math.max(dims, formatLength - 1);
    p += formatLength;
    const [points, limbs, colours] = [u16(), u16(), u16()];
    for (let k = 0; k < points; k++) {
      const n = u16(); // (`p += u16()` would read p before u16 moves it)
      p += n;
    }
    p += limbs * 4 + colours * 6;
    total += points;
  }
  const headerEnd = p;
  const fps = dv.getFloat32(p, true);
  const frames = dv.getUint32(p + 4, true);
  const data = p + 10;
  const conf = data + frames * total * dims * 4;
  const out = Buffer.alloc(headerEnd + 4 + frames * (4 + total * (dims + 1) * 4));
  buf.copy(out, 0, 0, headerEnd);
  out.writeFloatLE(0, 0);
  let q = headerEnd;
  q = out.writeUInt16LE(Math.round(fps), q);
  q = out.writeUInt16LE(frames, q);
  for (let f = 0; f < frames; f++) {
    q = out.writeUInt16LE(1, q);
    q = out.writeInt16LE(0, q);
    for (let k = 0; k < total; k++) {
      for (let d = 0; d < dims; d++) q = out.writeFloatLE(dv.getFloat32(data + ((f * total + k) * dims + d) * 4, true), q);
      q = out.writeFloatLE(dv.getFloat32(conf + (f * total + k) * 4, true), q);
    }
  }
  return out;
}

before(async () => {
  fs.mkdirSync(SHOTS, { recursive: true });
  browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    args: [
      '--headless',
      '--no-sandbox',
      '--disable-gpu',
      '--disable-quic',
      '--no-first-run',
      '--disable-background-networking',
      '--disable-component-update',
      '--disable-sync',
    ],
  });
  page = await browser.newPage({ viewport: { width: 1366, height: 768 } });
  page.on('pageerror', (e) => pageErrors.push(e.message));
  await page.goto(`${BASE}/`);
});

after(async () => {
  await browser?.close();
});

describe('signmotion web page against the real server', { concurrency: false }, () => {
  test('the dictionary lists the built-in signs and search narrows it', async () => {
    const api = await (await fetch(`${BASE}/v1/signs?limit=100`)).json();
    const signs = api.items;
    assert.ok(api.total <= 100, 'all signs fit one page of the API (the page itself pages on)');
    assert.ok(signs.length >= 12, `the service should ship at least 12 signs, has ${signs.length}`);
    await page.waitForSelector('#sign-list button');
    const slugs = await page.$$eval('#sign-list button', (bs) => bs.map((b) => b.dataset.slug));
    assert.deepEqual(new Set(slugs), new Set(signs.map((s) => s.slug)), 'the page lists exactly the API signs');
    const glosses = await page.$$eval('#sign-list .gloss', (g) => g.map((x) => x.textContent));
    assert.ok(glosses.every((g) => g.length > 0));

    // Search by a sign's gloss: the list narrows and keeps that sign.
    const target = signs[signs.length - 1];
    await page.fill('#sign-search', target.gloss);
    await page.waitForFunction(
      (n) => document.querySelectorAll('#sign-list button').length < n,
      signs.length,
      { timeout: 10_000 },
    );
    const found = await page.$$eval('#sign-list button', (bs) => bs.map((b) => b.dataset.slug));
    assert.ok(found.includes(target.slug), `searching "${target.gloss}" keeps ${target.slug}: ${found}`);
    await shot('01-dictionary-search');
    await page.fill('#sign-search', '');
    await page.waitForFunction((n) => document.querySelectorAll('#sign-list button').length === n, signs.length);
    await shot('01-dictionary');
  });

  test('choosing a sign computes it: non-empty plots and a moving 3D view', async () => {
    // Prefer a two-handed sign (the collision case).
    const slug = await page.$$eval('#sign-list button', (bs) => {
      const two = bs.find((b) => /two|both/i.test(b.textContent));
      return (two || bs[0]).dataset.slug;
    });
    await page.selectOption('#method', 'dmp');
    await page.click(`#sign-list button[data-slug="${slug}"]`);
    await page.waitForSelector('#sign-detail:not([hidden])');
    await page.waitForSelector('#demo-chart canvas');
    await page.waitForFunction(
      () => window.__signmotion.state.results.length > 0 || !document.getElementById('error').hidden,
      null,
      { timeout: JOB_TIMEOUT },
    );
    const problem = await page.$eval('#error', (e) => (e.hidden ? null : e.innerText));
    assert.equal(problem, null, `no error expected while computing ${slug}`);
    await page.waitForSelector('#result:not([hidden])');

    // Nine trajectory families, each with a canvas that has something drawn on it.
    const charts = await page.$$eval('#plots-traj figure.chart', (fs) =>
      fs.map((f) => ({ family: f.dataset.family, points: Number(f.dataset.points), series: Number(f.dataset.series) })),
    );
    assert.deepEqual(
      charts.map((c) => c.family),
      ['LW', 'RW', 'LE', 'RE', 'LRW', 'LEW', 'REW', 'LWO', 'RWO'],
    );
    for (const c of charts) {
      assert.ok(c.points > 1, `${c.family} has points`);
      assert.ok(c.series >= 6, `${c.family} has human and robot series (${c.series})`);
    }
    const inked = await page.$$eval('#plots-traj canvas', (cs) =>
      cs.map((c) => {
        const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        let n = 0;
        for (let i = 3; i < d.length; i += 4) if (d[i] > 0) n++;
        return n;
      }),
    );
    assert.ok(inked.length >= 9 && inked.every((n) => n > 200), `every plot has ink: ${inked}`);

    // Joint plots with their limits.
    await page.click('#tab-joints');
    await page.waitForSelector('#plots-joints figure.chart');
    const joints = await page.$$eval('#plots-joints figure.chart', (fs) => fs.map((f) => Number(f.dataset.series)));
    assert.ok(joints.length >= 6, `joint charts: ${joints.length}`);
    assert.ok(joints.every((n) => n >= 3), 'each joint chart has the trajectory and its two limits');
    await shot('02-joints');
    await page.click('#tab-traj');

    // The feasibility verdict is shown.
    const verdict = await page.$$eval('#feasibility tbody tr', (rows) =>
      Object.fromEntries(rows.map((r) => [r.querySelector('th').textContent, r.querySelector('td').textContent])),
    );
    assert.match(verdict.status, /^(feasible|infeasible)$/, `status: ${verdict.status}`);
    assert.match(verdict.feasible, /^(yes|no)$/);
    assert.ok(Number.isFinite(Number(verdict['min distance (mm)'])), `min distance: ${verdict['min distance (mm)']}`);

    // The outputs a robot can run are download links to the service, and each answers 200.
    const links = await page.$$eval('#downloads a[data-format]', (as) => as.map((a) => ({ format: a.dataset.format, href: a.href })));
    assert.ok(['joint-trajectory', 'rapid', 'inspire-csv'].every((f) => links.some((l) => l.format === f)), `robot download links: ${JSON.stringify(links)}`);
    for (const l of links) {
      const res = await page.request.get(l.href);
      assert.equal(res.status(), 200, `${l.format}: ${l.href} answers ${res.status()}`);
    }

    // The 3D view moves: play, and both the frame counter and the canvas pixels change.
    const ok = await page.evaluate(() => window.__signmotion.view.ok);
    assert.ok(ok, 'WebGL is available to the 3D view');
    const note = await page.$eval('#view-note', (e) => ({ links: e.dataset.links, text: e.textContent }));
    assert.equal(note.links, 'drawn', `the robot's links are posed and drawn: ${note.text}`);
    const meshes = await page.evaluate(() => window.__signmotion.view.robotGroup.children.filter((g) => g.visible && g.children.length).length);
    assert.ok(meshes >= 10, `links are visible (${meshes})`);
    // The links are drawn from the display meshes of GET /v1/robots/{id}/meshes (they arrive after
    // the robot's document; wait for them), each a three.js mesh with an index and normals.
    await page.waitForFunction(() => Number(document.getElementById('view3d').dataset.meshes) > 0, null, { timeout: 30_000 });
    const drawn = await page.evaluate(() => {
      const v = window.__signmotion.view;
      let shown = 0;
      let bad = 0;
      for (const { mesh } of v.linkParts.values()) {
        if (!mesh.visible) continue;
        shown++;
        const g = mesh.children[0].geometry;
        if (!g.index || !g.getAttribute('normal') || g.index.count % 3 || g.index.count === 0) bad++;
      }
      const c = document.getElementById('view3d').dataset;
      return { count: Number(c.meshes), triangles: Number(c.meshTriangles), shown, bad };
    });
    console.log(`3D view: ${drawn.count} links drawn from meshes, ${drawn.triangles} triangles`);
    assert.ok(drawn.count >= 20, `links drawn from their meshes: ${drawn.count}`);
    assert.equal(drawn.shown, drawn.count, 'every link with a mesh shows it (not its primitives)');
    assert.equal(drawn.bad, 0, 'every display mesh has an index and normals');
    assert.ok(drawn.triangles > 1000, `the meshes have triangles (${drawn.triangles})`);
    // "proxies" swaps the meshes for the collision primitives, and back.
    const parts = () =>
      page.evaluate(() => [...window.__signmotion.view.linkParts.values()].filter((p) => p.mesh.children.length).map((p) => [p.mesh.visible, p.proxies.visible]));
    await page.check('#show-proxies');
    assert.ok((await parts()).every(([m, p]) => !m && p), 'with "proxies" ticked the primitives are drawn');
    await page.uncheck('#show-proxies');
    assert.ok((await parts()).every(([m, p]) => m && !p), 'unticked, the meshes again');
    const before = await page.evaluate(() => window.__signmotion.view.frame);
    const png1 = await canvasPng('#view3d canvas');
    await page.click('#play');
    // Playing advances the path point; on a loaded machine the software-rendered frames come slowly,
    // so wait for the move (up to 20 s) rather than a fixed time. Then pause at once: playback loops,
    // and a slow screenshot could otherwise land back on frame 0 exactly.
    const started = Date.now();
    const advanced = await page
      .waitForFunction((b) => Math.abs(window.__signmotion.view.frame - b) >= 3, before, { timeout: 20_000 })
      .then(() => true, () => false);
    await page.click('#play'); // pause
    console.log(`3D view: 3 path points played in ${Date.now() - started} ms`);
    const afterFrame = await page.evaluate(() => window.__signmotion.view.frame);
    const png2 = await canvasPng('#view3d canvas');
    assert.ok(advanced, 'playing advanced the frame counter by 3 path points within 20 s');
    assert.notEqual(afterFrame, before, 'the paused frame is not the one playback started from');
    assert.ok(!png1.equals(png2), 'the 3D canvas changed between two screenshots');
    fs.writeFileSync(path.join(SHOTS, '03-view3d-a.png'), png1);
    fs.writeFileSync(path.join(SHOTS, '03-view3d-b.png'), png2);
    await shot('03-sign-result');
  });

  test('uploading the shared mocap demonstration (mirrored) runs a job to the end with progress', async (t) => {
    if (!fs.existsSync(MOCAP)) {
      t.skip(`skipped: shared data not found at ${MOCAP}`);
      return;
    }
    await page.setInputFiles('#upload-file', MOCAP);
    await page.check('#mocap-mirror');
    await page.click('#upload-run');
    await page.waitForSelector('#job:not([hidden])');
    // Progress lines are seen (round / stage / cost) while or after it runs.
    await page.waitForFunction(
      () => [...document.querySelectorAll('#job-log li')].some((li) => /round \d+ · [a-z_]+/.test(li.textContent)),
      null,
      { timeout: JOB_TIMEOUT },
    );
    await shot('04-upload-progress');
    await page.waitForFunction(
      () => {
        const s = window.__signmotion.state;
        return (s.subject?.kind === 'demo' && s.results.length > 0 && s.results[0].jobId) || !document.getElementById('error').hidden;
      },
      null,
      { timeout: JOB_TIMEOUT },
    );
    const problem = await page.$eval('#error', (e) => (e.hidden ? null : e.innerText));
    assert.equal(problem, null, 'the mocap upload runs without error');
    const log = await page.$$eval('#job-log li', (ls) => ls.map((l) => l.textContent));
    assert.ok(log.some((l) => /succeeded/.test(l)), `the job ended succeeded: ${log.slice(-3)}`);
    assert.ok(log.some((l) => /cost /.test(l)), 'a cost was reported');
    const status = await page.$eval('#job-status', (e) => e.innerText);
    assert.match(status, /succeeded/);
    const charts = await page.$$eval('#plots-traj figure.chart', (fs) => fs.length);
    assert.equal(charts, 9);
    await shot('04-upload-result');
  });

  test('a broken file shows the API problem document', async (t) => {
    // A native demonstration whose frame 1 lacks the right elbow: the service must say where.
    const arm = { wrist: [0.3, 0.2, 0], wrist_quat: [1, 0, 0, 0], elbow: [0.1, 0.25, -0.2] };
    const broken = {
      format: 'signmotion.demonstration/v1',
      frames: [
        { t: 0.0, left: arm, right: { ...arm, wrist: [0.3, -0.2, 0], elbow: [0.1, -0.25, -0.2] } },
        { t: 0.1, left: arm, right: { wrist: [0.3, -0.2, 0], wrist_quat: [1, 0, 0, 0] } },
      ],
    };
    const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'signmotion-e2e-broken-'));
    t.after(() => fs.rmSync(dir, { recursive: true, force: true }));
    const file = path.join(dir, 'broken.json');
    fs.writeFileSync(file, JSON.stringify(broken));
    // What the API itself says about this file.
    const res = await fetch(`${BASE}/v1/demonstrations`, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(broken) });
    assert.ok(res.status >= 400 && res.status < 500, `the API refuses it (${res.status})`);
    const apiProblem = await res.json();
    assert.ok(apiProblem.title, 'the API answers a problem document with a title');
    assert.equal(apiProblem.frame, 1, 'the API names the frame');

    await page.setInputFiles('#upload-file', file);
    await page.click('#upload-run');
    await page.waitForSelector('#error:not([hidden])', { timeout: 20_000 });
    const shown = await page.$eval('#error', (e) => e.innerText);
    assert.ok(shown.includes(apiProblem.title), `the page shows the title "${apiProblem.title}": ${shown}`);
    if (apiProblem.detail) assert.ok(shown.includes(apiProblem.detail), 'the page shows the detail');
    assert.ok(shown.includes(String(apiProblem.status ?? res.status)), 'the page shows the status');
    // Where it went wrong (JSON path, frame index, line...), every scalar member the service adds.
    for (const [k, v] of Object.entries(apiProblem)) {
      if (['type', 'title', 'detail', 'status', 'instance'].includes(k) || v === null || typeof v === 'object') continue;
      assert.ok(shown.includes(String(v)), `the page shows ${k} = ${v}`);
    }
    await shot('05-broken-file');
  });

  test('what reading a demonstration assumed is shown beside the result and on the job', async (t) => {
    // Elbows that do not move: the shoulder cannot be fitted, so it is placed by the fallback
    // (a shoulder_fallback warning), and the page must say so.
    const frames = [];
    for (let k = 0; k < 30; k++) {
      const a = 0.6 * Math.sin((k / 29) * Math.PI);
      const arm = (s) => {
        const elbow = [0.05, 0.22 * s, -0.2];
        const wrist = [elbow[0] + 0.25 * Math.cos(a), elbow[1] - 0.05 * s, elbow[2] + 0.25 * Math.sin(a)];
        return { wrist, wrist_quat: [1, 0, 0, 0], elbow };
      };
      frames.push({ t: k / 15, left: arm(1), right: arm(-1) });
    }
    const demo = { format: 'signmotion.demonstration/v1', name: 'still-elbows', frames };
    const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'signmotion-e2e-warn-'));
    t.after(() => fs.rmSync(dir, { recursive: true, force: true }));
    const file = path.join(dir, 'still-elbows.json');
    fs.writeFileSync(file, JSON.stringify(demo));
    await page.setInputFiles('#upload-file', file);
    await page.click('#upload-run');
    await page.waitForFunction(
      () => {
        const s = window.__signmotion.state;
        const mine = s.subject?.kind === 'demo' && s.subject.name === 'still-elbows.json' && s.resultsSubject === s.subject;
        return (mine && s.results.length > 0) || !document.getElementById('error').hidden;
      },
      null,
      { timeout: JOB_TIMEOUT },
    );
    const problem = await page.$eval('#error', (e) => (e.hidden ? null : e.innerText));
    assert.equal(problem, null, 'the upload runs without error');
    assert.equal(await page.$eval('#warnings', (e) => e.hidden), false, 'the warnings box is shown');
    const items = await page.$$eval('#warning-list li', (ls) => ls.map((l) => ({ code: l.dataset.code, text: l.textContent })));
    const fallback = items.filter((i) => i.code === 'shoulder_fallback');
    assert.equal(fallback.length, 2, `one shoulder_fallback per arm: ${JSON.stringify(items)}`);
    assert.ok(fallback.every((i) => /shoulder/.test(i.text) && /frames\[\*\]\.(left|right)\.shoulder/.test(i.text)), 'each says what and where');
    const status = await page.$eval('#job-status', (e) => e.innerText);
    assert.match(status, /2 warnings/, `the job line counts them: ${status}`);
    await shot('06-warnings');
  });

  test('an uploaded .pose clip shows its video landmarks beside the plots and 3D view, following the scrubber', async (t) => {
    if (!fs.existsSync(POSE_CLIP)) {
      t.skip(`skipped: shared data not found at ${POSE_CLIP}`);
      return;
    }
    const clip = visibleLandmarkCounts(fs.readFileSync(POSE_CLIP));
    assert.equal(clip.frames, 97, 'the clip has the 97 frames its README says');
    await page.setViewportSize({ width: 1600, height: 1000 });
    t.after(() => page.setViewportSize({ width: 1366, height: 768 }));
    assert.equal(await page.$eval('#method', (e) => e.value), 'dmp', 'the earlier test chose the paper method');
    await page.setInputFiles('#upload-file', POSE_CLIP);
    await page.click('#upload-run');
    await page.waitForFunction(
      () => {
        const s = window.__signmotion.state;
        // The results shown are this upload's (not the previous subject's, still there while it imports).
        return (s.resultsSubject === s.subject && s.subject?.name === 'sign_example_97f.pose' && s.results[0]?.jobId) || !document.getElementById('error').hidden;
      },
      null,
      { timeout: JOB_TIMEOUT },
    );
    const problem = await page.$eval('#error', (e) => (e.hidden ? null : e.innerText));
    assert.equal(problem, null, 'the .pose upload imports and retargets without error');
    await page.waitForSelector('#landmarks[data-state="drawn"]');
    await page.waitForSelector('#demo-chart canvas');

    const panel = () =>
      page.$eval('#landmarks', (e) => ({
        frame: Number(e.dataset.frame),
        frames: Number(e.dataset.frames),
        visible: Number(e.dataset.visible),
        readout: e.querySelector('.readout').textContent,
        label: e.querySelector('canvas').getAttribute('aria-label'),
      }));
    /** Moves the main scrubber to path point k, as a user dragging it does. */
    const scrubTo = (k) =>
      page.$eval(
        '#scrub',
        (e, v) => {
          e.value = String(v);
          e.dispatchEvent(new Event('input', { bubbles: true }));
        },
        k,
      );
    const points = Number(await page.$eval('#scrub', (e) => e.max)) + 1;
    assert.ok(points >= 2, `the result has path points (${points})`);
    /** The clip frame of path point k: the same normalised phase k / (N - 1). */
    const frameOf = (k) => Math.round((k / (points - 1)) * (clip.frames - 1));

    // The first path point shows the clip's first frame, with the landmarks the file has for it.
    let shown = await panel();
    assert.equal(shown.frames, clip.frames);
    assert.equal(shown.frame, 0);
    assert.equal(shown.visible, clip.counts[0], `frame 0: drawn ${shown.visible}, the file has ${clip.counts[0]} estimated points`);
    assert.match(shown.readout, /^frame 0 \/ 96, t = 0\.00 s/);
    const png0 = await canvasPng('#landmarks canvas');

    // A path point whose frame has the most landmarks (both hands seen), the one nearest the middle
    // of the sign, for the check and the screenshot.
    let best = 0;
    const mid = (points - 1) / 2;
    for (let k = 0; k < points; k++) {
      const [c, cb] = [clip.counts[frameOf(k)], clip.counts[frameOf(best)]];
      if (c > cb || (c === cb && Math.abs(k - mid) < Math.abs(best - mid))) best = k;
    }
    assert.ok(best > 0 && clip.counts[frameOf(best)] > clip.counts[0], 'some later frame has more landmarks than the first');
    await scrubTo(best);
    shown = await panel();
    const f = frameOf(best);
    assert.equal(shown.frame, f, `path point ${best} of ${points} shows clip frame ${f}`);
    assert.equal(shown.visible, clip.counts[f], `frame ${f}: drawn ${shown.visible}, the file has ${clip.counts[f]} estimated points`);
    assert.ok(shown.readout.startsWith(`frame ${f} / 96, t = ${(f / clip.fps).toFixed(2)} s`), shown.readout);
    assert.ok(shown.label.includes(`frame ${f} of 96`), `the canvas's label names the frame: ${shown.label}`);
    const png1 = await canvasPng('#landmarks canvas');
    assert.ok(!png0.equals(png1), 'the landmarks canvas changed with the scrubber');
    assert.equal(await page.evaluate(() => Math.round(window.__signmotion.view.frame)), best, 'the 3D view is at the same path point');

    // The last path point is the clip's last frame.
    await scrubTo(points - 1);
    shown = await panel();
    assert.equal(shown.frame, clip.frames - 1);
    assert.equal(shown.visible, clip.counts[clip.frames - 1]);

    // The screenshot for the issue: the demonstration chart, the 3D view and the landmarks, at `best`.
    await scrubTo(best);
    const boxes = await page.$$eval(['#sign-detail', '#result .result-top'].join(','), (es) =>
      es.map((e) => {
        const r = e.getBoundingClientRect();
        return { x: r.left + window.scrollX, y: r.top + window.scrollY, x2: r.right + window.scrollX, y2: r.bottom + window.scrollY };
      }),
    );
    assert.equal(boxes.length, 2);
    const x = Math.min(...boxes.map((b) => b.x)) - 4;
    const y = Math.min(...boxes.map((b) => b.y)) - 4;
    const clipBox = { x, y, width: Math.max(...boxes.map((b) => b.x2)) + 4 - x, height: Math.max(...boxes.map((b) => b.y2)) + 4 - y };
    await page.screenshot({ path: path.join(SHOTS, 'pose-import.png'), fullPage: true, clip: clipBox });
  });

  test('a .pose clip the page cannot read (v0.0) still imports on the server, and the panel says why', async (t) => {
    if (!fs.existsSync(POSE_CLIP)) {
      t.skip(`skipped: shared data not found at ${POSE_CLIP}`);
      return;
    }
    const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'signmotion-e2e-v0-'));
    t.after(() => fs.rmSync(dir, { recursive: true, force: true }));
    const file = path.join(dir, 'clip_v0.pose');
    fs.writeFileSync(file, asVersion0(fs.readFileSync(POSE_CLIP)));
    await page.setInputFiles('#upload-file', file);
    await page.click('#upload-run');
    await page.waitForFunction(
      () => {
        const s = window.__signmotion.state;
        // The results shown are this upload's (not the previous subject's, still there while it imports).
        return (s.resultsSubject === s.subject && s.subject?.name === 'clip_v0.pose' && s.results[0]?.jobId) || !document.getElementById('error').hidden;
      },
      null,
      { timeout: JOB_TIMEOUT },
    );
    const problem = await page.$eval('#error', (e) => (e.hidden ? null : e.innerText));
    assert.equal(problem, null, 'the service imports and retargets the v0.0 copy');
    const source = await page.$eval('#sign-meta', (e) => e.innerText);
    assert.match(source, /\.pose v0\.0/, `the service read it as v0.0: ${source}`);
    const shown = await page.$eval('#landmarks', (e) => ({
      hidden: e.hidden,
      state: e.dataset.state,
      canvasHidden: e.querySelector('canvas').hidden,
      note: e.querySelector('.lm-note').textContent,
    }));
    assert.deepEqual([shown.hidden, shown.state, shown.canvasHidden], [false, 'error', true], 'the panel shows a note instead of a drawing');
    assert.match(shown.note, /could not read the landmarks of clip_v0\.pose: \.pose version 0\.0 .* not read by the page/);
    assert.equal(await page.$eval('#result', (e) => e.hidden), false, "the server's result is shown all the same");
  });

  test('no script errors on the page', () => {
    assert.deepEqual(pageErrors, []);
  });
});
