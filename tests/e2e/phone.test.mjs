// The page at a phone's size (390×844) and a desktop's (1400×900), against the REAL server that
// scripts/e2e.sh starts (SIGNMOTION_URL): one column on the phone, no horizontal overflow at either
// size, plots that do not overlap and fit the column, and plots that explain themselves (axis labels
// with units, keys that tell the human from the robot by line style).
// Screenshots: docs/img/phone.png and docs/img/desktop.png (kept in the repository) and
// tests/e2e/screenshots/.

import { after, before, describe, test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const HERE = path.dirname(fileURLToPath(import.meta.url));
const ROOT = path.resolve(HERE, '..', '..');
const BASE = process.env.SIGNMOTION_URL;
const SHOTS = path.join(HERE, 'screenshots');
const DOCS = path.join(ROOT, 'docs', 'img');
const JOB_TIMEOUT = Number(process.env.SIGNMOTION_E2E_JOB_TIMEOUT_MS || 240_000);
if (!BASE) throw new Error('SIGNMOTION_URL is not set: run this test through scripts/e2e.sh, which starts the server');

const PHONE = { width: 390, height: 844 };
const DESKTOP = { width: 1400, height: 900 };

let browser;
let page;
const pageErrors = [];

before(async () => {
  fs.mkdirSync(SHOTS, { recursive: true });
  fs.mkdirSync(DOCS, { recursive: true });
  browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  page = await browser.newPage({ viewport: PHONE });
  page.on('pageerror', (e) => pageErrors.push(e.message));
  await page.goto(`${BASE}/`);
});
after(async () => {
  await browser?.close();
});

/** The page's widest extent against the viewport's width. */
const widths = () =>
  page.evaluate(() => ({ scroll: document.documentElement.scrollWidth, viewport: window.innerWidth, body: document.body.scrollWidth }));

/** Bounding boxes (page coordinates) of the elements matching `selector` that are displayed. */
const boxesOf = (selector) =>
  page.$$eval(selector, (es) =>
    es
      .filter((e) => e.offsetParent !== null)
      .map((e) => {
        const r = e.getBoundingClientRect();
        return { id: e.dataset.family || e.dataset.joint || e.id || e.className, x: r.left + scrollX, y: r.top + scrollY, w: r.width, h: r.height };
      }),
  );

/** Pairs of boxes that overlap by more than a pixel each way. */
function overlaps(boxes) {
  const out = [];
  for (let i = 0; i < boxes.length; i++) {
    for (let j = i + 1; j < boxes.length; j++) {
      const [a, b] = [boxes[i], boxes[j]];
      const dx = Math.min(a.x + a.w, b.x + b.w) - Math.max(a.x, b.x);
      const dy = Math.min(a.y + a.h, b.y + b.h) - Math.max(a.y, b.y);
      if (dx > 1 && dy > 1) out.push(`${a.id} × ${b.id}`);
    }
  }
  return out;
}

/** Every chart's drawn parts (title, canvas, key) inside its own figure and the viewport. */
const chartsInside = () =>
  page.$$eval('#plots-traj figure.chart, #demo-chart figure.chart', (fs) =>
    fs.flatMap((f) => {
      const fr = f.getBoundingClientRect();
      return [...f.querySelectorAll('.u-title, canvas, .plot-key')]
        .map((e) => [e, e.getBoundingClientRect()])
        .filter(([e, r]) => r.right > fr.right + 1 || r.left < fr.left - 1 || r.right > innerWidth + 1)
        .map(([e, r]) => `${f.dataset.family || 'demo'} ${e.className || e.tagName}: ${Math.round(r.left)}..${Math.round(r.right)} in ${Math.round(fr.left)}..${Math.round(fr.right)}`);
    }),
  );

async function layoutChecks(vp, name) {
  const w = await widths();
  assert.equal(w.viewport, vp.width);
  assert.ok(w.scroll <= vp.width, `${name}: no horizontal overflow (document ${w.scroll} px wide in a ${vp.width} px viewport)`);
  const charts = await boxesOf('#plots-traj figure.chart');
  assert.equal(charts.length, 9, `${name}: nine trajectory plots shown`);
  assert.ok(charts.every((c) => c.w > 150 && c.h > 150), `${name}: plots have room: ${JSON.stringify(charts.map((c) => [c.id, Math.round(c.w), Math.round(c.h)]))}`);
  const demo = await boxesOf('#demo-chart figure.chart');
  assert.deepEqual(overlaps([...charts, ...demo]), [], `${name}: no two plots overlap`);
  assert.deepEqual(await chartsInside(), [], `${name}: every plot's title, canvas and key stay inside its box and the viewport`);
  return { charts };
}

describe('the page on a phone and on a desktop', { concurrency: false }, () => {
  test('at 390×844: one column, no horizontal overflow, one plot per row, nothing overlapping', async () => {
    await page.waitForSelector('#sign-list button');
    // One column: the sidebar above the main column, both the viewport's width.
    const side = (await boxesOf('aside.side'))[0];
    const main = (await boxesOf('main'))[0];
    assert.ok(main.w >= 0.9 * PHONE.width, `the main column is ${Math.round(main.w)} px of ${PHONE.width}`);
    assert.ok(side.w >= 0.9 * PHONE.width, `the sidebar is ${Math.round(side.w)} px of ${PHONE.width}`);
    assert.ok(side.y + side.h <= main.y + 1, 'the sidebar is stacked above the main column');
    const header = (await boxesOf('header.top'))[0];
    assert.ok(header.w <= PHONE.width, `the header fits: ${header.w}`);
    let w = await widths();
    assert.ok(w.scroll <= PHONE.width, `no horizontal overflow before a sign is chosen (${w.scroll} px)`);

    // Choose a sign and wait for its result.
    const slug = await page.$eval('#sign-list button', (b) => b.dataset.slug);
    await page.click(`#sign-list button[data-slug="${slug}"]`);
    await page.waitForFunction(
      () => (window.__signmotion.state.results.length > 0 && !document.getElementById('result').hidden) || !document.getElementById('error').hidden,
      null,
      { timeout: JOB_TIMEOUT },
    );
    assert.equal(await page.$eval('#error', (e) => (e.hidden ? null : e.innerText)), null, `no error computing ${slug}`);
    await page.waitForSelector('#demo-chart canvas');
    const { charts } = await layoutChecks(PHONE, 'phone');
    // One plot per row: every plot at the same left edge, each below the one before.
    const lefts = new Set(charts.map((c) => Math.round(c.x)));
    assert.equal(lefts.size, 1, `one column of plots (left edges ${[...lefts]})`);
    for (let k = 1; k < charts.length; k++) assert.ok(charts[k].y >= charts[k - 1].y + charts[k - 1].h - 1, `${charts[k].id} is below ${charts[k - 1].id}`);
    assert.ok(charts.every((c) => c.w >= 0.8 * main.w), 'each plot takes the column');
    // The sign's description reads as lines of text, not a word a line.
    const desc = await page.$eval('#sign-desc', (e) => ({ w: e.getBoundingClientRect().width, text: e.textContent }));
    if (desc.text) assert.ok(desc.w >= 0.8 * main.w, `the description has the column's width (${Math.round(desc.w)} px)`);
    // The joint plots too.
    await page.click('#tab-joints');
    await page.waitForSelector('#plots-joints figure.chart');
    const joints = await boxesOf('#plots-joints figure.chart');
    assert.ok(joints.length >= 6, `joint plots: ${joints.length}`);
    assert.deepEqual(overlaps(joints), [], 'no two joint plots overlap');
    assert.equal(new Set(joints.map((c) => Math.round(c.x))).size, 1, 'one joint plot per row');
    w = await widths();
    assert.ok(w.scroll <= PHONE.width, `no horizontal overflow on the joints tab (${w.scroll} px)`);
    await page.click('#tab-traj');
    await page.screenshot({ path: path.join(DOCS, 'phone.png'), fullPage: true });
    fs.copyFileSync(path.join(DOCS, 'phone.png'), path.join(SHOTS, 'phone.png'));
  });

  test("at 390×844 a problem's long words (its urn: type) wrap within the column", async (t) => {
    const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'signmotion-e2e-phone-'));
    t.after(() => fs.rmSync(dir, { recursive: true, force: true }));
    const file = path.join(dir, 'broken.json');
    fs.writeFileSync(file, JSON.stringify({ format: 'signmotion.demonstration/v1', frames: [{ t: 0 }] }));
    await page.setInputFiles('#upload-file', file);
    await page.click('#upload-run');
    await page.waitForSelector('#error:not([hidden])', { timeout: 20_000 });
    assert.equal(await page.$eval('#result', (e) => e.hidden), true, "the earlier sign's result is cleared under the error");
    assert.equal(await page.$eval('#sign-detail', (e) => e.hidden), true, "the earlier sign's detail is cleared too");
    const box = (await boxesOf('#error'))[0];
    assert.ok(box.w >= 0.85 * PHONE.width, `the problem box has the column's width (${Math.round(box.w)} px)`);
    const dds = await page.$$eval('#error dd', (ds) => ds.map((d) => ({ text: d.textContent, w: d.getBoundingClientRect().width, h: d.getBoundingClientRect().height, lh: parseFloat(getComputedStyle(d).lineHeight) || 16 })));
    assert.ok(dds.length > 0, 'the problem lists its fields');
    for (const d of dds) {
      // A value wraps where it must, not a character a line: at most about 40 characters' worth of lines.
      const lines = Math.round(d.h / d.lh);
      assert.ok(lines <= Math.max(1, Math.ceil(d.text.length / 20)), `"${d.text}" takes ${lines} lines in ${Math.round(d.w)} px`);
    }
    const w = await widths();
    assert.ok(w.scroll <= PHONE.width, `no horizontal overflow with the problem shown (${w.scroll} px)`);
    await page.screenshot({ path: path.join(SHOTS, 'phone-problem.png'), fullPage: true });
  });

  test('an empty search says no sign matches; the shown method is not started twice', async () => {
    await page.fill('#sign-search', 'xyzzy-no-such-sign');
    await page.waitForFunction(() => document.querySelectorAll('#sign-list button').length === 0, null, { timeout: 10_000 });
    await page.waitForFunction(() => /No sign matches/.test(document.getElementById('sign-count').textContent));
    assert.equal(await page.$eval('#sign-count', (e) => e.textContent), 'No sign matches "xyzzy-no-such-sign".');
    await page.fill('#sign-search', '');
    await page.waitForFunction(() => document.querySelectorAll('#sign-list button').length > 0);
    assert.match(await page.$eval('#sign-count', (e) => e.textContent), /^\d+ signs?$/);
    // A sign's result shown: "Retarget with the chosen method" has nothing new to do.
    const slug = await page.$eval('#sign-list button', (b) => b.dataset.slug);
    await page.click(`#sign-list button[data-slug="${slug}"]`);
    await page.waitForFunction(() => window.__signmotion.state.results.length > 0 && !document.getElementById('result').hidden, null, { timeout: JOB_TIMEOUT });
    assert.equal(await page.$eval('#compute', (b) => b.disabled), true, 'the button is off while its result is shown');
  });

  test('at 1400×900: no horizontal overflow, plots side by side without overlap', async () => {
    await page.setViewportSize(DESKTOP);
    // Back to a sign's result (the failed upload above may have cleared it).
    const slug = await page.$eval('#sign-list button', (b) => b.dataset.slug);
    await page.click(`#sign-list button[data-slug="${slug}"]`);
    await page.waitForFunction(
      () => (window.__signmotion.state.results.length > 0 && !document.getElementById('result').hidden) || !document.getElementById('error').hidden,
      null,
      { timeout: JOB_TIMEOUT },
    );
    assert.equal(await page.$eval('#error', (e) => (e.hidden ? null : e.innerText)), null);
    // The charts refit after the resize (debounced); wait until they fit their boxes.
    await page.waitForFunction(() => {
      const fs = [...document.querySelectorAll('#plots-traj figure.chart')];
      return fs.length === 9 && fs.every((f) => f.querySelector('canvas').getBoundingClientRect().width <= f.getBoundingClientRect().width + 1);
    });
    const { charts } = await layoutChecks(DESKTOP, 'desktop');
    assert.ok(new Set(charts.map((c) => Math.round(c.y))).size < charts.length, 'at a desktop width some plots share a row');
    const side = (await boxesOf('aside.side'))[0];
    const main = (await boxesOf('main'))[0];
    assert.ok(side.x + side.w <= main.x + 1, 'the sidebar is beside the main column');
    // The similarity table is in the page's flow, not a nested scroll box.
    const sim = await page.$eval('#similarity', (e) => {
      const scrollers = [];
      for (let p = e; p && p !== document.body; p = p.parentElement) {
        const s = getComputedStyle(p);
        if (/(auto|scroll)/.test(s.overflowY) && p.scrollHeight > p.clientHeight + 1) scrollers.push(p.className || p.id);
      }
      return scrollers;
    });
    assert.deepEqual(sim, [], 'no box between the similarity table and the page scrolls');
    const rows = await page.$$eval('#similarity-table tbody th[scope=row]', (ths) => ths.map((t) => t.textContent));
    assert.ok(rows.includes('LW left wrist position') && rows.includes('LRW left wrist relative to right wrist'), `the similarity rows are spelled out: ${rows.slice(0, 6)}`);
    await page.screenshot({ path: path.join(DOCS, 'desktop.png'), fullPage: true });
    fs.copyFileSync(path.join(DOCS, 'desktop.png'), path.join(SHOTS, 'desktop.png'));
  });

  test('the plots explain themselves: axis labels with units, keys naming the human and the robot apart', async () => {
    const charts = await page.$$eval('#plots-traj figure.chart, #demo-chart figure.chart', (fs) =>
      fs.map((f) => ({
        family: f.dataset.family || 'demo',
        title: f.querySelector('.u-title')?.textContent || '',
        labels: [f.dataset.xLabel, f.dataset.yLabel].filter(Boolean),
        ink: (() => {
          // uPlot draws axis labels on the canvas, outermost: the y label in the left 16 px (its
          // labelSize), the x label in the bottom 16 px. Count the inked pixels of those bands.
          const c = f.querySelector('canvas');
          const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
          const px = Math.round(16 * devicePixelRatio);
          let y = 0;
          let x = 0;
          for (let r = 0; r < c.height; r++) for (let k = 0; k < px - 2; k++) if (d[(r * c.width + k) * 4 + 3] > 0) y++;
          for (let r = c.height - px + 2; r < c.height; r++) for (let k = px; k < c.width; k++) if (d[(r * c.width + k) * 4 + 3] > 0) x++;
          return { x, y };
        })(),
        uplotLegend: !!f.querySelector('.u-legend'),
        key: [...f.querySelectorAll('.plot-key > span[data-source], .plot-key > span[data-part], .plot-key > span[data-axis]')].map((s) => ({
          source: s.dataset.source || null,
          part: s.dataset.part || null,
          axis: s.dataset.axis || null,
          text: s.textContent,
          dash: s.querySelector('line')?.getAttribute('stroke-dasharray') || null,
          colour: s.querySelector('line')?.getAttribute('stroke'),
        })),
      })),
    );
    assert.equal(charts.length, 10, 'nine trajectory plots and the demonstration');
    const names = { LW: /left wrist/, RW: /right wrist/, LE: /left elbow/, RE: /right elbow/, LRW: /left wrist relative to right/, LEW: /left elbow relative to left wrist/, REW: /right elbow relative to right wrist/, LWO: /left wrist orientation/, RWO: /right wrist orientation/ };
    for (const c of charts) {
      assert.equal(c.labels.length, 2, `${c.family}: two axis labels (${c.labels})`);
      assert.ok(c.labels.every((l) => l.trim().length > 3), `${c.family}: labelled axes ${JSON.stringify(c.labels)}`);
      assert.ok(c.ink.x > 30 && c.ink.y > 30, `${c.family}: the axis labels are drawn on the canvas (inked pixels x ${c.ink.x}, y ${c.ink.y})`);
      assert.ok(!c.uplotLegend, `${c.family}: no padded uPlot legend`);
      if (c.family === 'demo') {
        assert.deepEqual(c.labels, ['time (s)', 'position (m)']);
        const parts = c.key.filter((k) => k.part);
        assert.deepEqual(parts.map((k) => [k.part, !!k.dash]), [['wrist', false], ['elbow', true]], 'the demonstration key: wrist solid, elbow dashed');
        continue;
      }
      assert.match(c.title, names[c.family], `${c.family} is spelled out: ${c.title}`);
      assert.match(c.labels[0], /normalised time/);
      assert.match(c.labels[1], /\((m|0–1|unitless)\)/, `${c.family}: the y axis says its unit: ${c.labels[1]}`);
      const human = c.key.filter((k) => k.source === 'human');
      const robot = c.key.filter((k) => k.source === 'a');
      assert.equal(human.length, 1, `${c.family}: the key names the human once`);
      assert.equal(robot.length, 1, `${c.family}: the key names robot A once`);
      assert.match(human[0].text, /human/);
      assert.match(robot[0].text, /robot/);
      assert.ok(human[0].dash && !robot[0].dash, `${c.family}: the human's swatch is dashed (${human[0].dash}), the robot's solid (${robot[0].dash})`);
      const axes = c.key.filter((k) => k.axis);
      assert.ok(axes.length >= 3 && new Set(axes.map((a) => a.colour)).size === axes.length, `${c.family}: one colour per axis`);
      // No pure red with pure green for x and y (the hardest pair for colour-blind readers).
      const [x, y] = axes.map((a) => a.colour.toLowerCase());
      assert.ok(!(x === '#d62728' && y === '#2ca02c'), `${c.family}: x and y are not red and green`);
    }
    // Joint plots: the unit on the axis.
    await page.click('#tab-joints');
    await page.waitForSelector('#plots-joints figure.chart');
    const joints = await page.$$eval('#plots-joints figure.chart', (fs) => fs.map((f) => [f.dataset.xLabel, f.dataset.yLabel].filter(Boolean)));
    assert.ok(joints.length >= 6 && joints.every((l) => l.length === 2 && /\(rad\)/.test(l[1])), `joint plots in rad: ${JSON.stringify(joints[0])}`);
    await page.click('#tab-traj');
  });

  test('no script errors on the page', () => {
    assert.deepEqual(pageErrors, []);
  });
});
