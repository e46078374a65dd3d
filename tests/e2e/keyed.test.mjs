// End-to-end test of the page against a REAL server that has an API key configured (scripts/e2e.sh
// starts it beside the open one and names it in SIGNMOTION_KEYED_URL, its key in SIGNMOTION_KEY):
// an upload without a key is refused and the page says where to give one; with the key entered in
// the page's "API key" field the same upload is accepted and retargeted; the key stays in this
// browser for the next visit and is never sent on reads.

import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const HERE = path.dirname(fileURLToPath(import.meta.url));
const ROOT = path.resolve(HERE, '..', '..');
const BASE = process.env.SIGNMOTION_KEYED_URL;
const KEY = process.env.SIGNMOTION_KEY;
const JOB_TIMEOUT = Number(process.env.SIGNMOTION_E2E_JOB_TIMEOUT_MS || 240_000);
if (!BASE || !KEY) throw new Error('SIGNMOTION_KEYED_URL / SIGNMOTION_KEY are not set: run this test through scripts/e2e.sh');

let browser;
let context;
before(async () => {
  browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  context = await browser.newContext({ viewport: { width: 1366, height: 768 } });
});
after(async () => {
  await browser?.close();
});

test('with API keys configured, uploads need the key entered in the page, which keeps it', async (t) => {
  const page = await context.newPage();
  const sent = [];
  page.on('request', (r) => sent.push({ method: r.method(), url: r.url(), auth: r.headers().authorization || null }));
  await page.goto(`${BASE}/`);
  await page.waitForSelector('#sign-list button');

  // A dictionary sign's demonstration, uploaded as a file.
  const sign = JSON.parse(fs.readFileSync(path.join(ROOT, 'assets', 'signs', 'hello.json'), 'utf8'));
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'signmotion-e2e-keyed-'));
  t.after(() => fs.rmSync(dir, { recursive: true, force: true }));
  const file = path.join(dir, 'hello-demo.json');
  fs.writeFileSync(file, JSON.stringify(sign.demonstration));

  // No key: the service refuses the write and the page says where to give one.
  assert.equal(await page.$eval('#api-key', (e) => e.value), '', 'no key at first');
  await page.setInputFiles('#upload-file', file);
  await page.click('#upload-run');
  await page.waitForSelector('#error:not([hidden])', { timeout: 20_000 });
  const refused = await page.$eval('#error', (e) => e.innerText);
  assert.match(refused, /401/, `the page shows the status: ${refused}`);
  assert.match(refused, /API key/, `the page says a key is needed and where: ${refused}`);

  // The key entered: the same upload is accepted and retargeted.
  await page.fill('#api-key', KEY);
  await page.setInputFiles('#upload-file', file);
  await page.click('#upload-run');
  await page.waitForFunction(
    () => window.__signmotion.state.results.length > 0 || !document.getElementById('error').hidden,
    null,
    { timeout: JOB_TIMEOUT },
  );
  const problem = await page.$eval('#error', (e) => (e.hidden ? null : e.innerText));
  assert.equal(problem, null, 'no problem with the key');
  const writes = sent.filter((r) => r.method !== 'GET');
  assert.ok(writes.some((r) => r.auth === `Bearer ${KEY}`), 'the writes carry the key');
  assert.ok(sent.filter((r) => r.method === 'GET').every((r) => r.auth === null), 'reads never carry it');
  const jobs = await (await fetch(`${BASE}/v1/jobs`)).json();
  assert.ok(jobs.total >= 1, 'the job was created by the keyed upload');

  // The key is kept in this browser: a new page of the same context has it.
  const again = await context.newPage();
  await again.goto(`${BASE}/`);
  await again.waitForSelector('#sign-list button');
  assert.equal(await again.$eval('#api-key', (e) => e.value), KEY, 'the key is remembered');
  await page.screenshot({ path: path.join(HERE, 'screenshots', '20-keyed-upload.png'), fullPage: true });
});
