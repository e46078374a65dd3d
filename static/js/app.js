// The page: dictionary, submission, job progress, plots, 3D view, downloads.

import { api, ApiError, apiKey, followJob, jobOf, listItems, setApiKey } from './api.js';
import { FAMILY_TITLES, drawDemonstration, drawJoints, drawTrajectories, fitAll, setPlayhead } from './plots.js';
import { jointGroups, jointLimits, outcomeCsv, similarityGroups } from './series.js';
import { View3D } from './view3d.js';
import { checkAgainst, makeFk, robotModel } from './kinematics.js';
import { readPose } from './pose.js';
import { LandmarksPanel } from './landmarks.js';
import { renderProgress } from './progress.js';

/** The methods the engine offers (crates/core `Method::ALL`), with the labels shown. */
const METHODS = [
  ['dmp', 'DMP (paper)'],
  ['pure-ik', 'Pure IK'],
  ['position-scaling', 'Position scaling'],
  ['affine', 'Affine'],
];
const methodLabel = (m) => (METHODS.find(([id]) => id === m) || [m, m])[1];
/** The collision margin used when the result does not say its own (core `Options::safety_margin`). */
const DEFAULT_MARGIN = 0.01;

const $ = (id) => document.getElementById(id);
const el = (tag, attrs = {}, ...children) => {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v;
    else if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
    else if (v !== undefined && v !== null && v !== false) e.setAttribute(k, v === true ? '' : v);
  }
  for (const c of children.flat(Infinity)) if (c !== null && c !== undefined) e.append(c);
  return e;
};

/** Replaces a node's children, skipping the null/false of conditional parts. */
const fill = (node, ...children) =>
  node.replaceChildren(...children.flat(Infinity).filter((c) => c !== null && c !== undefined && c !== false));

const state = {
  robots: [],
  robotDoc: null,
  /**
   * What is being shown: {kind: 'sign', slug, entry} or {kind: 'demo', id, name, clip}; `clip` is
   * set for an uploaded `.pose` file: {pose} as the page's reader parsed it, or {error}.
   */
  subject: null,
  /** The results shown: [{key: 'a'|'b', method, label, outcome, jobId}]. */
  results: [],
  /** Incremented on every load, so that a late answer of an older load is dropped. */
  generation: 0,
  jobs: new Map(),
  jointGroup: null,
};

let view = null;
/** The "Video landmarks" panel (shown for uploaded `.pose` clips). */
let landmarks = null;

// ---------- errors ----------

/** Shows an API error as its problem document says it: title, detail, where (path, frame, line...). */
function showProblem(err, context) {
  const box = $('error');
  const p = err instanceof ApiError ? err.problem : { title: String(err?.message || err) };
  const known = new Set(['type', 'title', 'detail', 'status', 'instance', 'errors']);
  const rows = Object.entries(p).filter(([k, v]) => !known.has(k) && v !== null && typeof v !== 'object');
  const fieldRows = Object.entries(p).filter(([k, v]) => !known.has(k) && v && typeof v === 'object' && !Array.isArray(v));
  fill(
    box,
    el('h2', {}, p.title || 'Error'),
    context ? el('p', { class: 'muted small' }, context) : null,
    p.detail ? el('p', { class: 'detail' }, String(p.detail)) : null,
    err instanceof ApiError && err.status === 401
      ? el('p', { class: 'hint' }, 'This service needs an API key for uploads and jobs: enter yours in the "API key" field at the top, then try again.')
      : null,
    el(
      'dl',
      {},
      p.status ? [el('dt', {}, 'status'), el('dd', {}, String(p.status))] : null,
      rows.map(([k, v]) => [el('dt', {}, k), el('dd', {}, String(v))]),
      fieldRows.map(([k, v]) => [el('dt', {}, k), el('dd', {}, JSON.stringify(v))]),
      p.type && p.type !== 'about:blank' ? [el('dt', {}, 'type'), el('dd', {}, p.type)] : null,
    ),
    Array.isArray(p.errors) && p.errors.length
      ? el(
          'ul',
          {},
          p.errors.map((e) =>
            el('li', {}, typeof e === 'string' ? e : Object.entries(e).map(([k, v]) => `${k}: ${typeof v === 'object' ? JSON.stringify(v) : v}`).join(' · ')),
          ),
        )
      : null,
  );
  box.hidden = false;
  box.scrollIntoView({ block: 'nearest' });
}

function clearProblem() {
  $('error').hidden = true;
  $('error').replaceChildren();
}

// ---------- robots and methods ----------

async function loadRobots() {
  for (const [id, label] of METHODS) {
    $('method').append(el('option', { value: id }, label));
    $('method-b').append(el('option', { value: id }, label));
  }
  try {
    const body = await api.robots();
    state.robots = listItems(body, 'robots').map((r) => (typeof r === 'string' ? { id: r } : r));
    for (const r of state.robots) $('robot').append(el('option', { value: r.id }, r.name || r.id));
    if (!state.robots.length) $('robot').append(el('option', { value: '' }, '(service default)'));
    $('service-status').textContent = `service up · ${state.robots.length} robot(s)`;
    await loadRobotDoc();
  } catch (e) {
    $('service-status').textContent = 'service unreachable';
    showProblem(e, 'Loading the robots');
  }
}

async function loadRobotDoc() {
  const id = $('robot').value;
  if (!id) return;
  state.robotDoc = await api.robot(id);
  state.fk = makeFk(robotModel(state.robotDoc));
  if (view) view.setRobot(robotModel(state.robotDoc) || state.robotDoc);
  // The meshes (about a megabyte) arrive after the document: until then, and for links without a
  // mesh, the view draws the primitives.
  loadRobotMeshes(id);
}

async function loadRobotMeshes(id) {
  if (!view || !view.ok) return;
  try {
    const doc = await api.robotMeshes(id);
    if ($('robot').value === id) view.setMeshes(doc);
  } catch (e) {
    showProblem(e, 'Loading the robot meshes for the 3D view (its primitives are drawn instead)');
  }
}

// ---------- dictionary ----------

let searchTimer = null;
let languagesSeen = new Set();

async function loadSigns() {
  const q = $('sign-search').value.trim();
  const language = $('sign-language').value;
  try {
    const body = await api.allSigns({ q, language });
    renderSigns(body.items, body);
  } catch (e) {
    showProblem(e, 'Searching the dictionary');
  }
}

function renderSigns(signs, body) {
  const list = $('sign-list');
  list.replaceChildren(
    ...signs.map((s) =>
      el(
        'li',
        {},
        el(
          'button',
          {
            type: 'button',
            'data-slug': s.slug,
            'aria-current': state.subject?.slug === s.slug ? 'true' : 'false',
            onclick: () => chooseSign(s.slug),
          },
          el('span', { class: 'gloss' }, s.gloss || s.slug),
          el('span', { class: 'lang' }, s.language || ''),
          el('span', { class: 'meaning' }, s.meaning || ''),
          el('span', {}, (s.tags || []).map((t) => el('span', { class: 'tag' }, t)), s.provenance ? el('span', { class: 'tag' }, s.provenance) : null),
        ),
      ),
    ),
  );
  const total = body && Number.isFinite(body.total) ? body.total : signs.length;
  $('sign-count').textContent = signCount(signs.length, total);
  for (const s of signs) {
    if (s.language && !languagesSeen.has(s.language)) {
      languagesSeen.add(s.language);
      $('sign-language').append(el('option', { value: s.language }, s.language));
    }
  }
}

/** What the dictionary's count line says: how many are listed, or that the search found none. */
function signCount(shown, total) {
  const q = $('sign-search').value.trim();
  const language = $('sign-language').value;
  const filter = [q ? `"${q}"` : '', language ? `in ${language}` : ''].filter(Boolean).join(' ');
  if (!shown) return filter ? `No sign matches ${filter}.` : 'The dictionary has no signs.';
  if (shown === total && !filter) return `${total} sign${total === 1 ? '' : 's'}`;
  return `${shown} of ${total} sign${total === 1 ? '' : 's'}${filter ? ` matching ${filter}` : ''}`;
}

async function chooseSign(slug) {
  clearProblem();
  let entry;
  try {
    entry = await api.sign(slug);
  } catch (e) {
    return showProblem(e, `Loading the sign ${slug}`);
  }
  const sign = entry.sign || entry;
  state.subject = { kind: 'sign', slug, entry: sign };
  for (const b of $('sign-list').querySelectorAll('button')) b.setAttribute('aria-current', String(b.dataset.slug === slug));
  renderSignDetail(sign, entry.demonstration || sign.demonstration);
  revealMain();
  await loadResults();
}

function renderSignDetail(sign, demo) {
  $('sign-detail').hidden = false;
  $('empty').hidden = true;
  $('sign-h').textContent = sign.gloss || sign.slug;
  const meta = [
    ['language', sign.language],
    ['meaning', sign.meaning],
    ['tags', (sign.tags || []).join(', ')],
    ['provenance', typeof sign.provenance === 'object' ? JSON.stringify(sign.provenance) : sign.provenance],
    ['frames', demo?.frames?.length],
    ['duration', demo?.frames?.length ? `${(demo.frames.at(-1).t - demo.frames[0].t).toFixed(2)} s` : undefined],
    ['source', demo?.source],
  ].filter(([, v]) => v !== undefined && v !== '');
  $('sign-meta').replaceChildren(...meta.map(([k, v]) => el('div', {}, el('dt', {}, k), el('dd', {}, String(v)))));
  $('sign-desc').textContent = sign.description || '';
  if (demo) drawDemonstration($('demo-chart'), demo);
  else $('demo-chart').textContent = 'The entry carries no demonstration.';
}

// ---------- jobs ----------

function jobPanel(show) {
  $('job').hidden = !show;
}

function logJob(label, job, how) {
  const p = job.progress || {};
  const parts = [label, job.status];
  if (p.round !== undefined) parts.push(`round ${p.round}`);
  if (p.stage) parts.push(p.stage);
  if (p.iteration !== undefined) parts.push(`it ${p.iteration}`);
  if (Number.isFinite(p.cost)) parts.push(`cost ${p.cost.toExponential(3)}`);
  const line = parts.join(' · ');
  const log = $('job-log');
  if (log.lastElementChild?.textContent !== line) {
    log.append(el('li', { 'data-how': how }, line));
    while (log.children.length > 200) log.firstElementChild.remove();
    log.scrollTop = log.scrollHeight;
  }
  renderJobStatus();
}

function renderJobStatus() {
  $('job-status').replaceChildren(
    ...[...state.jobs.values()].map((j) =>
      el(
        'div',
        { 'data-job': j.id },
        el('span', { class: `badge ${j.status}` }, j.status),
        `${j.label}: job ${String(j.id).slice(0, 8)}`,
        j.warnings?.length ? el('span', { class: 'job-warnings', title: j.warnings.map((w) => w.message).join('\n') }, ` · ${j.warnings.length} warning${j.warnings.length > 1 ? 's' : ''}`) : '',
      ),
    ),
  );
  $('job-cancel').disabled = ![...state.jobs.values()].some((j) => j.status === 'queued' || j.status === 'running');
  renderProgress($('job-progress'), [...state.jobs.values()]);
  if (!state.jobs.size) jobPanel(false);
}

/** Follows a job to its end, with live progress; resolves with the result document or throws. */
async function runJob(job, label, generation) {
  const id = job.id;
  state.jobs.set(id, { id, label, status: job.status || 'queued', warnings: job.warnings || [], job });
  jobPanel(true);
  logJob(label, job, 'start');
  const final = await followJob(id, (j, how) => {
    if (generation !== state.generation) return;
    state.jobs.set(id, { id, label, status: j.status, warnings: j.warnings || [], job: j });
    logJob(label, j, how);
  });
  if (final.status !== 'succeeded') {
    const err = final.error;
    const problem = typeof err === 'object' && err ? err : { title: `The ${label} job ${final.status}`, detail: err ? String(err) : undefined };
    throw new ApiError(0, problem);
  }
  return { outcome: await api.jobTrajectory(id), jobId: id };
}

/** The result of `method` for the current subject: from the store when it is there, else by a job. */
async function obtain(method, generation) {
  const robot = $('robot').value;
  const label = methodLabel(method);
  const s = state.subject;
  if (s.kind === 'sign') {
    const r = await api.signTrajectory(s.slug, robot, method);
    if (r.status === 202) return runJob(jobOf(r.body), label, generation);
    // The stored result names its job in Content-Location (/v1/jobs/{id}/trajectory): the job's
    // route has the robot formats.
    const m = /\/v1\/jobs\/([^/]+)\/trajectory/.exec(r.headers?.get('content-location') || '');
    return { outcome: r.body, jobId: m ? decodeURIComponent(m[1]) : r.body?.job_id || null };
  }
  const r = await api.postJob({ demonstration_id: s.id, method, ...(robot ? { robot } : {}) });
  return runJob(jobOf(r.body), label, generation);
}

/** The robot and methods chosen, as one string (what a result shown was computed for). */
const selectionKey = () => [$('robot').value, $('method').value, $('method-b').value === $('method').value ? '' : $('method-b').value].join('|');

/**
 * The "Retarget with the chosen method" button: enabled only when the chosen robot and methods are
 * not what is shown or being computed already, so that it never starts a duplicate job.
 */
function syncCompute() {
  const b = $('compute');
  const busy = state.computing === selectionKey() && state.computingSubject === state.subject;
  const shown = state.shownFor === selectionKey() && state.resultsSubject === state.subject && state.results.length > 0;
  b.disabled = !state.subject || busy || shown;
  b.title = busy ? 'Computing the chosen method now' : shown ? 'The result of the chosen method is shown' : '';
}

async function loadResults() {
  if (!state.subject) return;
  const forKey = selectionKey();
  const generation = ++state.generation;
  clearProblem();
  if (state.resultsSubject !== state.subject) {
    // Never show one subject's result under another's name.
    $('result').hidden = true;
    view?.pause();
    setPlayhead(null);
    state.results = [];
  }
  state.jobs.clear();
  $('job-log').replaceChildren();
  renderJobStatus();
  const wanted = [['a', $('method').value]];
  if ($('method-b').value && $('method-b').value !== $('method').value) wanted.push(['b', $('method-b').value]);
  state.computing = forKey;
  state.computingSubject = state.subject;
  syncCompute();
  const settled = await Promise.allSettled(wanted.map(([, m]) => obtain(m, generation)));
  if (generation !== state.generation) return;
  state.computing = null;
  syncCompute();
  const results = [];
  settled.forEach((s, k) => {
    const [key, method] = wanted[k];
    if (s.status === 'fulfilled') results.push({ key, method, label: `${key.toUpperCase()} ${methodLabel(method)}`, ...s.value });
    else showProblem(s.reason, `Retargeting with ${methodLabel(method)}`);
  });
  if (!results.length || results[0].key !== 'a') return;
  state.results = results;
  state.resultsSubject = state.subject;
  state.shownFor = forKey;
  syncCompute();
  showResults();
}

// ---------- submission ----------

/** How an uploaded file is sent: content type by extension (the service picks the importer by it). */
function uploadRequest(file) {
  const name = file.name.toLowerCase();
  const stem = file.name.replace(/\.[^.]*$/, '');
  if (name.endsWith('.csv')) {
    return { type: 'text/csv', query: new URLSearchParams({ name: stem, mirror: String($('mocap-mirror').checked) }).toString() };
  }
  if (name.endsWith('.pose')) return { type: 'application/x-pose', query: new URLSearchParams({ name: stem }).toString() };
  return { type: 'application/json', query: '' };
}

/** The video landmarks of an uploaded `.pose` file, read by the page itself: {pose} or {error}. */
function readClip(buffer) {
  try {
    return { pose: readPose(buffer) };
  } catch (error) {
    return { error };
  }
}

/** Shows the current subject's video landmarks, or hides the panel when it has none. */
function showLandmarks() {
  const clip = state.subject?.clip;
  if (!clip) landmarks.setPose(null);
  else if (clip.error) landmarks.setError(state.subject.name, clip.error);
  else landmarks.setPose(clip.pose, state.subject.name);
}

async function submitUpload(ev) {
  ev.preventDefault();
  clearProblem();
  const file = $('upload-file').files[0];
  if (!file) return showProblem(new Error('Choose a file first.'));
  const { type, query } = uploadRequest(file);
  $('upload-run').disabled = true;
  try {
    const body = await file.arrayBuffer();
    const r = await api.postDemonstration(body, type, query);
    const summary = r.body || {};
    const id = summary.id;
    state.subject = { kind: 'demo', id, name: file.name, clip: type === 'application/x-pose' ? readClip(body) : null };
    for (const b of $('sign-list').querySelectorAll('button')) b.setAttribute('aria-current', 'false');
    // The stored demonstration as the service imported it (mirrored, resampled... as it says).
    let stored = null;
    try {
      stored = (await api.demonstration(id)).demonstration;
    } catch (_) {
      /* shown without its plot */
    }
    renderSignDetail({ gloss: summary.name || file.name, slug: id, provenance: `uploaded (${summary.source || type})` }, stored);
    $('sign-meta').prepend(el('div', {}, el('dt', {}, 'id'), el('dd', {}, String(id))));
    revealMain();
    await loadResults();
  } catch (e) {
    clearShown();
    showProblem(e, `Uploading ${file.name}`);
  } finally {
    $('upload-run').disabled = false;
  }
}

/** On a phone (one column) the result is below the dictionary: bring it into view. */
function revealMain() {
  if (window.matchMedia('(max-width: 700px)').matches) $('main').scrollIntoView({ block: 'start' });
}

/** Clears what is shown (after a failed upload: no earlier subject's result under its error). */
function clearShown() {
  state.generation++;
  state.subject = null;
  state.results = [];
  state.resultsSubject = null;
  view?.pause();
  setPlayhead(null);
  $('result').hidden = true;
  $('sign-detail').hidden = true;
  $('empty').hidden = false;
  for (const b of $('sign-list').querySelectorAll('button')) b.setAttribute('aria-current', 'false');
  state.jobs.clear();
  $('job-log').replaceChildren();
  renderJobStatus();
  syncCompute();
}

// ---------- results ----------

/** Largest distance (m) allowed between the page's posed model and the server's achieved points. */
const FK_TOLERANCE = 1e-4;

/**
 * Per path point and link (robot document order), the link poses to draw, and a sentence saying
 * where they come from: the result's own `link_poses` when it has them; else the page's forward
 * kinematics of the served model, used only when it agrees with the server's achieved wrists and
 * elbows (every one of them on a link origin within FK_TOLERANCE); else none.
 */
function linkPosesOf(outcome) {
  const lp = outcome.link_poses;
  if (Array.isArray(lp) && lp.length === outcome.times.length && Array.isArray(lp[0])) {
    return { poses: lp, how: "link meshes (simplified for display) at the result's link poses" };
  }
  if (!state.fk) return { poses: null, how: 'the robot document has no kinematic model and the result no link poses, so the links are not drawn' };
  const poses = outcome.positions.map((row) => state.fk(row, outcome.joint_names));
  const dev = checkAgainst(poses, outcome.achieved);
  state.fkDeviation = dev;
  if (!(dev <= FK_TOLERANCE)) {
    return { poses: null, how: `the served model posed here misses the server's achieved wrists/elbows by ${(dev * 1000).toFixed(2)} mm, so the links are not drawn` };
  }
  return {
    poses,
    how: `link meshes (simplified for display) posed by forward kinematics of the served model; it meets the server's achieved wrists and elbows to ${dev.toExponential(1)} m`,
  };
}

function showResults() {
  $('result').hidden = false;
  $('empty').hidden = true;
  const [a] = state.results;
  const o = a.outcome;
  const limits = jointLimits(state.robotDoc);
  drawTrajectories($('plots-traj'), state.results);
  const groups = jointGroups(o.joint_names);
  const sel = $('joint-group');
  if (sel.options.length !== groups.length) {
    sel.replaceChildren(...groups.map((g) => el('option', { value: g.id }, g.label)));
  }
  if (!$('plots-joints').hidden) drawJoints($('plots-joints'), state.results, limits, sel.value);
  renderWarnings();
  renderFeasibility();
  renderSimilarity();
  renderDownloads();
  // Before the 3D view: its first frame moves the landmarks to the clip's matching frame.
  showLandmarks();
  if (view && view.ok) {
    const { poses, how } = linkPosesOf(o);
    const margin = o.options?.safety_margin ?? DEFAULT_MARGIN;
    view.pause();
    $('play').textContent = 'Play';
    $('play').setAttribute('aria-pressed', 'false');
    view.setResult(o, poses, margin);
    $('scrub').max = String(o.times.length - 1);
    const prims = poses ? ' Links without a mesh (all of them with "proxies" ticked) are drawn from their collision primitives.' : '';
    $('view-note').textContent = `Robot (${a.label}): ${how}.${prims} Blue dots: the robot's elbows and wrists; orange: the demonstrator's arms and wrist paths.`;
    $('view-note').dataset.links = poses ? 'drawn' : 'absent';
  }
}

/** One line per warning: its code, what was assumed, and where (field, frames). */
function warningItem(w) {
  const where = [w.path, w.frames ? `frames ${w.frames[0]}–${w.frames[1]}` : null].filter(Boolean).join(', ');
  return el('li', { 'data-code': w.code }, el('code', {}, w.code), ' ', w.message, where ? el('span', { class: 'muted' }, ` (${where})`) : '');
}

/** The results' warnings (what reading the demonstration assumed), each once. */
function renderWarnings() {
  const seen = new Map();
  for (const r of state.results) for (const w of r.outcome.warnings || []) seen.set(`${w.code}|${w.message}`, w);
  $('warning-list').replaceChildren(...[...seen.values()].map(warningItem));
  $('warnings').hidden = seen.size === 0;
}

function renderFeasibility() {
  const rs = state.results;
  const rows = [
    ['status', (o) => o.status],
    ['feasible', (o) => o.feasibility?.feasible],
    ['collision free', (o) => o.feasibility?.collision_free],
    ['within position limits', (o) => o.feasibility?.within_position_limits],
    ['within velocity limits', (o) => o.feasibility?.within_velocity_limits],
    ['min distance (mm)', (o) => (Number.isFinite(o.feasibility?.min_distance) ? (o.feasibility.min_distance * 1000).toFixed(1) : '–')],
    ['closest pair', (o) => (o.feasibility?.min_distance_pair || []).join(' – ')],
    ['colliding segments', (o) => o.feasibility?.colliding_segments],
    ['rounds used', (o) => o.rounds_used],
    ['duration (s)', (o) => (o.times?.length ? (o.times.at(-1) - o.times[0]).toFixed(2) : '–')],
  ];
  const cell = (v) => (v === true ? el('td', { class: 'yes' }, 'yes') : v === false ? el('td', { class: 'no' }, 'no') : el('td', {}, v === undefined ? '–' : String(v)));
  $('feasibility').replaceChildren(
    el('thead', {}, el('tr', {}, el('th', {}, ''), rs.map((r) => el('th', { scope: 'col' }, r.label)))),
    el('tbody', {}, rows.map(([name, f]) => el('tr', {}, el('th', { scope: 'row' }, name), rs.map((r) => cell(f(r.outcome)))))),
  );
}

function renderSimilarity() {
  const rs = state.results;
  const perResult = rs.map((r) => similarityGroups(r.outcome.similarity));
  const box = $('similarity');
  const titles = [];
  for (const gs of perResult) for (const g of gs) if (!titles.find((t) => t.key === g.key)) titles.push(g);
  if (!titles.length) {
    fill(box, el('p', { class: 'muted small' }, 'The result carries no similarity metrics.'));
    return;
  }
  const body = [];
  for (const { key, title } of titles) {
    const maps = perResult.map((gs) => new Map(gs.find((g) => g.key === key)?.rows || []));
    const names = [...new Set(maps.flatMap((m) => [...m.keys()]))];
    body.push(el('tr', { class: 'group' }, el('th', { colspan: String(rs.length + 1), scope: 'colgroup' }, title)));
    for (const name of names) {
      const vals = maps.map((m) => m.get(name));
      const finite = vals.filter(Number.isFinite);
      const best = rs.length > 1 && finite.length > 1 ? Math.min(...finite) : NaN;
      body.push(
        el(
          'tr',
          {},
          el('th', { scope: 'row' }, name, FAMILY_TITLES[name] ? el('span', { class: 'muted small spelled' }, ` ${FAMILY_TITLES[name].split(' — ')[1].replace(/, normalised$/, '')}`) : null),
          vals.map((v) => el('td', { class: v === best ? 'best' : '' }, Number.isFinite(v) ? fmtNum(v) : '–')),
        ),
      );
    }
  }
  fill(
    box,
    el(
      'table',
      { class: 'table', id: 'similarity-table' },
      el('thead', {}, el('tr', {}, el('th', {}, ''), rs.map((r) => el('th', { scope: 'col' }, r.label)))),
      el('tbody', {}, body),
    ),
    el(
      'p',
      { class: 'muted small' },
      'LW–RE: curves min-max normalised per axis (dimensionless); LRW, LEW, REW in m; LWO, RWO geodesic angle in rad (the _euler rows as the paper computed them).',
      rs.length > 1 ? ' Bold: the smaller value.' : '',
    ),
  );
}

function fmtNum(v) {
  const a = Math.abs(v);
  return a !== 0 && (a < 1e-3 || a >= 1e4) ? v.toExponential(2) : v.toFixed(4);
}

function download(name, type, text) {
  const url = URL.createObjectURL(new Blob([text], { type }));
  const a = el('a', { href: url, download: name });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

function renderDownloads() {
  const box = $('downloads');
  const base = state.subject.kind === 'sign' ? state.subject.slug : `demo-${String(state.subject.id).slice(0, 8)}`;
  box.replaceChildren(
    ...state.results.flatMap((r) => [
      el(
        'button',
        { type: 'button', class: 'secondary', onclick: () => download(`${base}-${r.method}.json`, 'application/json', JSON.stringify(r.outcome, null, 2)) },
        `${r.label} JSON`,
      ),
      el(
        'button',
        {
          type: 'button',
          class: 'secondary',
          onclick: async () => {
            // The service's CSV when the job is known; otherwise the same table from the document.
            let csv;
            try {
              csv = r.jobId ? await api.jobTrajectoryCsv(r.jobId) : outcomeCsv(r.outcome);
            } catch (e) {
              return showProblem(e, 'Downloading the CSV');
            }
            download(`${base}-${r.method}.csv`, 'text/csv', csv);
          },
        },
        `${r.label} CSV`,
      ),
      // Outputs a robot can run, straight from the service (GET /v1/jobs/{id}/trajectory?format=).
      ...(r.jobId ? ROBOT_FORMATS.map(([format, label, ext]) =>
        el(
          'a',
          {
            class: 'button secondary',
            'data-format': format,
            href: `/v1/jobs/${encodeURIComponent(r.jobId)}/trajectory?format=${format}`,
            download: `${base}-${r.method}-${ext}`,
            title: ROBOT_FORMAT_TITLES[format],
          },
          `${r.label} ${label}`,
        )) : []),
    ]),
  );
}

/** The robot formats of the downloads: [format, button label, file name end]. */
const ROBOT_FORMATS = [
  ['joint-trajectory', 'ROS JointTrajectory', 'joint-trajectory.json'],
  ['joint-trajectory-yaml', 'ROS YAML', 'joint-trajectory.yaml'],
  ['rapid', 'RAPID (YuMi, zip)', 'rapid.zip'],
  ['inspire-csv', 'Inspire hands CSV', 'inspire.csv'],
  ['inspire', 'Inspire hands JSON', 'inspire.json'],
  ['csv&rate=100', 'samples 100 Hz CSV', '100hz.csv'],
];
const ROBOT_FORMAT_TITLES = {
  'joint-trajectory': 'trajectory_msgs/JointTrajectory (ROS 2), 100 Hz, positions, velocities, accelerations',
  'joint-trajectory-yaml': 'trajectory_msgs/JointTrajectory (ROS 2) as YAML, 100 Hz',
  rapid: 'ABB RAPID modules T_ROB_L and T_ROB_R, synchronised MoveAbsJ at 25 Hz',
  'inspire-csv': 'Inspire hand actuator targets 0-1000 (1000 = open), 100 Hz',
  inspire: 'Inspire hand actuator targets 0-1000 (1000 = open), 100 Hz, with the mapping',
  'csv&rate=100': 'The trajectory sampled at 100 Hz with velocities and accelerations',
};

// ---------- wiring ----------

function setupPlayer() {
  const play = $('play');
  const setPlaying = (on) => {
    if (!view?.outcome) return;
    on ? view.play() : view.pause();
    play.textContent = on ? 'Pause' : 'Play';
    play.setAttribute('aria-pressed', String(on));
  };
  play.addEventListener('click', () => setPlaying(!view.playing));
  $('scrub').addEventListener('input', (e) => {
    setPlaying(false);
    view.setFrame(Number(e.target.value));
  });
  $('speed').addEventListener('change', (e) => (view.speed = Number(e.target.value)));
  $('show-proxies').addEventListener('change', (e) => view.setShowProxies(e.target.checked));
  view.setShowProxies($('show-proxies').checked); // a browser may restore the box on reload
  view.renderer?.domElement.addEventListener('keydown', (e) => {
    if (e.key === ' ') {
      e.preventDefault();
      setPlaying(!view.playing);
    } else if (e.key === 'ArrowRight' || e.key === 'ArrowLeft') {
      e.preventDefault();
      setPlaying(false);
      view.setFrame(Math.round(view.frame) + (e.key === 'ArrowRight' ? 1 : -1));
    }
  });
  view.onFrame = (frame, t) => {
    $('scrub').value = String(frame);
    const phase = view.n > 1 ? frame / (view.n - 1) : 0;
    setPlayhead(phase);
    landmarks.showPhase(phase);
    $('frame-readout').textContent = `point ${frame.toFixed(1)} / ${view.n - 1} · t ${t.toFixed(2)} s`;
    const hit = view.current;
    $('clearance').textContent = hit ? `clearance ${(hit.distance * 1000).toFixed(1)} mm < margin ${(view.margin * 1000).toFixed(0)} mm: ${(hit.pair || []).join(' – ')}` : '';
  };
}

function setupTabs() {
  const tabs = [
    ['tab-traj', 'plots-traj'],
    ['tab-joints', 'plots-joints'],
  ];
  const select = (tabId) => {
    for (const [t, p] of tabs) {
      $(t).setAttribute('aria-selected', String(t === tabId));
      $(p).hidden = t !== tabId;
    }
    $('joint-group-label').hidden = tabId !== 'tab-joints';
    if (tabId === 'tab-joints' && state.results.length) {
      drawJoints($('plots-joints'), state.results, jointLimits(state.robotDoc), $('joint-group').value);
    }
    if (tabId === 'tab-traj') fitAll();
  };
  for (const [t] of tabs) $(t).addEventListener('click', () => select(t));
  $('joint-group').addEventListener('change', () => drawJoints($('plots-joints'), state.results, jointLimits(state.robotDoc), $('joint-group').value));
}

async function main() {
  view = new View3D($('view3d'));
  landmarks = new LandmarksPanel($('landmarks'));
  setupPlayer();
  setupTabs();
  $('sign-search').addEventListener('input', () => {
    clearTimeout(searchTimer);
    searchTimer = setTimeout(loadSigns, 200);
  });
  $('sign-language').addEventListener('change', loadSigns);
  $('upload-form').addEventListener('submit', submitUpload);
  $('api-key').value = apiKey();
  $('api-key').addEventListener('input', () => setApiKey($('api-key').value));
  $('compute').addEventListener('click', loadResults);
  $('method').addEventListener('change', loadResults);
  $('method-b').addEventListener('change', loadResults);
  $('robot').addEventListener('change', async () => {
    await loadRobotDoc();
    await loadResults();
  });
  $('job-cancel').addEventListener('click', async () => {
    for (const j of state.jobs.values()) {
      if (j.status === 'queued' || j.status === 'running') {
        try {
          await api.cancelJob(j.id);
        } catch (e) {
          showProblem(e, 'Cancelling the job');
        }
      }
    }
  });
  let resizeTimer = null;
  window.addEventListener('resize', () => {
    clearTimeout(resizeTimer);
    resizeTimer = setTimeout(() => {
      fitAll();
      landmarks.refresh();
    }, 150);
  });
  // For the end-to-end test and for curious readers: the live state and the 3D view.
  window.__signmotion = { state, view, landmarks };
  await loadRobots();
  await loadSigns();
}

main();
