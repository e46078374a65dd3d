// The job progress panel: per job, the stage spelled out, the round of the method's budget, the
// iteration, the elapsed time and a bar of rounds done out of `options.max_rounds`.
// The raw event log stays in app.js (behind a <details> toggle in index.html).

/** The engine's stages (core `retarget::Stage`, openapi `Progress.stage`) as a user reads them. */
export const STAGE_LABELS = {
  preprocess: 'Preparing the demonstration',
  learn_dmp: 'Learning the movement primitives (DMP)',
  joint_trajectory: 'Joint trajectory (step 1)',
  check: 'Collision check',
  shift_starts_goals: 'Shifting starts/goals (step 2)',
  optimise_starts_goals: 'Optimising starts/goals (step 3)',
  timing: 'Timing under the velocity limits',
  done: 'Finishing',
};

const STATUS_LABELS = {
  queued: 'Waiting for a worker',
  running: 'Running',
  succeeded: 'Finished',
  failed: 'Failed',
  cancelled: 'Cancelled',
};

export const stageLabel = (stage) => STAGE_LABELS[stage] || (stage ? String(stage).replace(/_/g, ' ') : '');

/** When the page first saw each job (ms, Date.now()), for the elapsed time of jobs without `started_at`. */
const firstSeen = new Map();
/** When each job was seen ending, so that its elapsed time stops. */
const endSeen = new Map();
let ticker = null;
let lastArgs = null;

const FINAL = new Set(['succeeded', 'failed', 'cancelled']);

function fmtDuration(ms) {
  const s = Math.max(0, Math.round(ms / 1000));
  if (s < 60) return `${s} s`;
  const m = Math.floor(s / 60);
  return `${m} min ${String(s % 60).padStart(2, '0')} s`;
}

/** Milliseconds the job has been running (or ran), by the server's `started_at` when it is sane. */
function elapsedOf(job) {
  const now = endSeen.get(job.id) ?? Date.now();
  const started = Date.parse(job.started_at || '');
  const finished = Date.parse(job.finished_at || '');
  if (Number.isFinite(started) && Number.isFinite(finished) && finished >= started) return finished - started;
  if (Number.isFinite(started) && now >= started - 1000) return Math.max(0, now - started);
  return now - (firstSeen.get(job.id) ?? now);
}

function h(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) if (v !== undefined && v !== null) e.setAttribute(k, String(v));
  for (const c of children.flat()) if (c !== null && c !== undefined && c !== false) e.append(c);
  return e;
}

const fact = (key, name, value) => h('div', { 'data-fact': key }, h('dt', {}, name), h('dd', {}, value));

/** One job's block. `entry`: {id, label, status, job} (job: the last job object seen). */
function jobBlock(entry) {
  const job = entry.job || {};
  const status = entry.status || job.status || 'queued';
  const p = job.progress || {};
  const maxRounds = Number(job.options?.max_rounds);
  const loop = (job.method || '') === 'dmp' && Number.isFinite(maxRounds) && maxRounds > 0;
  const round = Number.isFinite(p.round) ? p.round : null;
  const final = FINAL.has(status);
  const elapsed = elapsedOf({ ...job, id: entry.id });

  const stage = final ? STATUS_LABELS[status] : status === 'running' && p.stage ? stageLabel(p.stage) : STATUS_LABELS[status] || status;
  const facts = [];
  if (loop && round !== null && round > 0) facts.push(fact('round', 'round', `${round} of ${maxRounds}`));
  if (Number.isFinite(p.iteration) && !final) facts.push(fact('iteration', 'iteration', String(p.iteration)));
  if (Number.isFinite(p.cost)) facts.push(fact('cost', 'cost', p.cost.toExponential(2)));
  if (status !== 'queued') facts.push(fact('elapsed', final ? 'took' : 'elapsed', fmtDuration(elapsed)));

  // The bar: rounds done out of the budget (the loop may stop earlier, once the result is feasible).
  let bar;
  let note = null;
  if (status === 'succeeded') {
    bar = h('progress', { max: 1, value: 1, 'aria-label': `${entry.label}: finished` });
  } else if (loop && round !== null && !final) {
    const done = Math.max(0, round - 1);
    bar = h('progress', { max: maxRounds, value: done, 'aria-label': `${entry.label}: ${done} of at most ${maxRounds} rounds done` });
    if (done > 0 && status === 'running') {
      const per = elapsed / done;
      note = `${done} of at most ${maxRounds} rounds done; it stops earlier once the trajectory is feasible. If it uses every round, about ${fmtDuration(per * (maxRounds - done))} more.`;
    } else {
      note = `${done} of at most ${maxRounds} rounds done; it stops earlier once the trajectory is feasible.`;
    }
  } else if (!final) {
    bar = h('progress', { 'aria-label': `${entry.label}: ${stage}` }); // indeterminate: no budget known
  } else {
    bar = h('progress', { max: 1, value: 0, 'aria-label': `${entry.label}: ${status}` });
  }
  return h(
    'div',
    { class: 'jp', 'data-job': entry.id, 'data-status': status, 'data-stage': p.stage || '' },
    h('div', {}, h('span', { class: 'jp-label' }, entry.label), ' — ', h('span', { class: 'jp-stage' }, stage)),
    facts.length ? h('dl', { class: 'jp-facts' }, facts) : null,
    bar,
    note ? h('p', { class: 'jp-note muted small' }, note) : null,
  );
}

/**
 * Draws the progress of `entries` (the page's jobs: {id, label, status, job}) into `container`,
 * and keeps the elapsed times ticking once a second while any job runs.
 */
export function renderProgress(container, entries) {
  lastArgs = [container, entries];
  const now = Date.now();
  for (const e of entries) {
    if (!firstSeen.has(e.id)) firstSeen.set(e.id, now);
    if (FINAL.has(e.status) && !endSeen.has(e.id)) endSeen.set(e.id, now);
  }
  container.replaceChildren(...entries.map(jobBlock));
  const live = entries.some((e) => !FINAL.has(e.status));
  if (live && !ticker) {
    ticker = setInterval(() => {
      if (lastArgs && lastArgs[0].isConnected) renderProgress(...lastArgs);
    }, 1000);
  } else if (!live && ticker) {
    clearInterval(ticker);
    ticker = null;
  }
}
