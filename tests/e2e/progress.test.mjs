// The job progress panel against the REAL server (scripts/e2e.sh, SIGNMOTION_URL): a long job shows
// its stage spelled out, "round n of max_rounds", the iteration, the elapsed time and a bar before it
// ends, with the raw log folded away; Cancel ends it as cancelled, on the page and on the server.
//
// The page has no options form, so the test lengthens the job by adding options to the page's own
// POST /v1/jobs on its way out: 1000 path points, 4 rounds, 800 iterations a pass to a 1e-12 relative
// cost decrease (1000 × 4 × 6 × 800 = 19.2 million path-point iterations, within the service's
// ceiling of 20 million), for hands that clap (they collide, so the loop has work to do).

import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const HERE = path.dirname(fileURLToPath(import.meta.url));
const BASE = process.env.SIGNMOTION_URL;
const SHOTS = path.join(HERE, 'screenshots');
if (!BASE) throw new Error('SIGNMOTION_URL is not set: run this test through scripts/e2e.sh, which starts the server');
const ROUNDS = 4;
const LONG = { points: 1000, max_rounds: ROUNDS, joint: { cost_tolerance: 1e-12, max_iterations: 800 } };
const STAGES = ['Preparing the demonstration', 'Learning the movement primitives (DMP)', 'Joint trajectory (step 1)', 'Collision check', 'Shifting starts/goals (step 2)', 'Optimising starts/goals (step 3)'];

let browser;
let page;
const pageErrors = [];
before(async () => {
  fs.mkdirSync(SHOTS, { recursive: true });
  browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  page = await browser.newPage({ viewport: { width: 1366, height: 768 } });
  page.on('pageerror', (e) => pageErrors.push(e.message));
  await page.goto(`${BASE}/`);
});
after(async () => {
  await browser?.close();
});

/** A two-armed demonstration: the hands clap (the wrists meet at the midline, twice). */
function clap() {
  const frames = [];
  for (let k = 0; k < 60; k++) {
    const gap = 0.2 * Math.abs(Math.cos((k / 59) * 2 * Math.PI)); // 0.2 m apart .. touching
    const arm = (s) => ({
      wrist: [0.35, (gap / 2) * s, 0.05 + 0.03 * Math.sin(k / 9)],
      wrist_quat: [1, 0, 0, 0],
      elbow: [0.12 + 0.02 * Math.sin(k / 7), 0.22 * s, -0.18 + 0.03 * Math.cos(k / 11)],
    });
    frames.push({ t: k / 20, left: arm(1), right: arm(-1) });
  }
  return { format: 'signmotion.demonstration/v1', name: 'long-clap', frames };
}

test('a long job shows its stage, round of the budget, iteration and time; Cancel ends it as cancelled', async (t) => {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'signmotion-e2e-progress-'));
  t.after(() => fs.rmSync(dir, { recursive: true, force: true }));
  const file = path.join(dir, 'long-clap.json');
  fs.writeFileSync(file, JSON.stringify(clap()));
  let jobId = null;
  // Whatever happens, do not leave a long job running for the tests after this one.
  t.after(async () => {
    if (jobId) await fetch(`${BASE}/v1/jobs/${jobId}`, { method: 'DELETE' }).catch(() => {});
  });
  await page.route('**/v1/jobs', async (route) => {
    const req = route.request();
    if (req.method() !== 'POST') return route.continue();
    const body = { ...JSON.parse(req.postData() || '{}'), options: LONG };
    const res = await route.fetch({ postData: JSON.stringify(body) });
    const job = await res.json();
    jobId = job.id;
    await route.fulfill({ response: res, json: job });
  });
  await page.setInputFiles('#upload-file', file);
  await page.click('#upload-run');
  await page.waitForSelector('#job:not([hidden])', { timeout: 30_000 });

  // Running, in a stage of the loop, with its round of the budget and an iteration.
  const running = '#job-progress .jp[data-status="running"]';
  await page.waitForSelector(`${running} [data-fact="round"]`, { timeout: 60_000 });
  await page.waitForSelector(`${running} [data-fact="iteration"]`, { timeout: 60_000 });
  // Read in one evaluation: the panel is redrawn on every event and every second.
  const seen = await page.evaluate((sel) => {
    const e = document.querySelector(sel);
    return {
      stage: e.querySelector('.jp-stage').textContent,
      round: e.querySelector('[data-fact="round"] dd').textContent,
      iteration: e.querySelector('[data-fact="iteration"] dd').textContent,
      elapsed: e.querySelector('[data-fact="elapsed"] dd')?.textContent,
      bar: { max: e.querySelector('progress').max, value: e.querySelector('progress').value, label: e.querySelector('progress').getAttribute('aria-label') },
      box: e.getBoundingClientRect().toJSON(),
      note: e.querySelector('.jp-note')?.textContent || '',
    };
  }, running);
  assert.ok(STAGES.includes(seen.stage), `the stage is spelled out for users: "${seen.stage}"`);
  assert.match(seen.round, new RegExp(`^\\d+ of ${ROUNDS}$`), `round of the budget: ${seen.round}`);
  assert.match(seen.iteration, /^\d+$/);
  assert.match(seen.elapsed || '', /^\d+ s|min/, `elapsed time: ${seen.elapsed}`);
  assert.equal(seen.bar.max, ROUNDS, 'the bar measures rounds out of max_rounds');
  const round = Number(seen.round.split(' ')[0]);
  assert.equal(seen.bar.value, round - 1, 'the bar is at the rounds done');
  assert.match(seen.note, new RegExp(`^${round - 1} of at most ${ROUNDS} rounds done`), `the bar is explained: ${seen.note}`);
  assert.ok(seen.box.width > 300 && seen.box.height > 20, `the progress is drawn in the main column: ${JSON.stringify(seen.box)}`);
  const main = await page.$eval('main', (m) => m.getBoundingClientRect().toJSON());
  assert.ok(seen.box.left >= main.left && seen.box.right <= main.right, 'the progress is in the main area');
  assert.ok(seen.box.top < 768, 'the progress is above the fold');
  // The elapsed time moves on its own while nothing else changes.
  await page.waitForFunction(
    (before) => document.querySelector('#job-progress .jp [data-fact="elapsed"] dd')?.textContent !== before,
    seen.elapsed,
    { timeout: 5_000 },
  );
  // The raw log is there, folded behind a toggle.
  const raw = await page.$eval('details.job-raw', (d) => ({ open: d.open, lines: d.querySelectorAll('#job-log li').length, visible: d.querySelector('#job-log').checkVisibility() }));
  assert.deepEqual([raw.open, raw.visible], [false, false], 'the raw log is folded away');
  assert.ok(raw.lines > 0, 'the raw log has lines');
  await page.screenshot({ path: path.join(SHOTS, 'progress-running.png') });

  // Cancel: the page and the server say cancelled.
  assert.ok(jobId, 'the page created a job');
  assert.equal(await page.$eval('#job-cancel', (b) => b.disabled), false, 'Cancel is enabled while the job runs');
  await page.click('#job-cancel');
  await page.waitForSelector('#job-progress .jp[data-status="cancelled"]', { timeout: 60_000 });
  // Ended: nothing redraws the panel any more.
  const ended = await page.$eval('#job-progress .jp', (e) => ({ stage: e.querySelector('.jp-stage').textContent, status: e.dataset.status, bar: e.querySelector('progress').value }));
  assert.deepEqual(ended, { stage: 'Cancelled', status: 'cancelled', bar: 0 });
  assert.match(await page.$eval('#job-status', (e) => e.innerText), /cancelled/);
  assert.equal(await page.$eval('#job-cancel', (b) => b.disabled), true, 'nothing left to cancel');
  const server = await (await fetch(`${BASE}/v1/jobs/${jobId}`)).json();
  assert.equal(server.status, 'cancelled', 'the server has the job cancelled');
  await page.screenshot({ path: path.join(SHOTS, 'progress-cancelled.png') });
  await page.unroute('**/v1/jobs');
});

test('no script errors on the page', () => {
  assert.deepEqual(pageErrors, []);
});
