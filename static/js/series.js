// Pure transforms from the result document (`signmotion.result/v1`) to plotted series.
// No DOM here, so the e2e test and a reader can reason about them alone.

/** Normalised time of n path points: 0 .. 1 (the paper's Fig. 6 plots against normalised time). */
export function normalisedTime(n) {
  if (n <= 1) return n === 1 ? [0] : [];
  return Array.from({ length: n }, (_, i) => i / (n - 1));
}

/** Column `axis` of a list of vectors. */
export const column = (rows, axis) => (rows || []).map((r) => r[axis]);

/**
 * Min-max normalisation of one series to [0, 1], as the metrics do (core `metrics::normalise_minmax`:
 * an axis that does not move, range under 1e-6, maps to 0).
 */
export function minMax(values) {
  let lo = Infinity;
  let hi = -Infinity;
  for (const v of values) {
    if (v < lo) lo = v;
    if (v > hi) hi = v;
  }
  const span = hi - lo;
  if (!(span > 1e-6)) return values.map(() => 0);
  return values.map((v) => (v - lo) / span);
}

/** a - b, point by point (the relative trajectories of paper Eq. 3). */
export function sub(a, b) {
  const n = Math.min(a.length, b.length);
  const out = new Array(n);
  for (let i = 0; i < n; i++) out[i] = [a[i][0] - b[i][0], a[i][1] - b[i][1], a[i][2] - b[i][2]];
  return out;
}

/** Quaternions `[w,x,y,z]` made sign-continuous (q and -q are one rotation; plots should not jump). */
export function continuousQuats(qs) {
  const out = [];
  let prev = null;
  for (const q of qs || []) {
    let c = q.slice();
    if (prev && prev[0] * c[0] + prev[1] * c[1] + prev[2] * c[2] + prev[3] * c[3] < 0) c = c.map((v) => -v);
    out.push(c);
    prev = c;
  }
  return out;
}

/** The trajectory families of the plots, by name: how to get each from an ArmTrajectories object. */
export const FAMILIES = {
  // Absolute positions, min-max normalised per axis (as the metrics and the paper's Fig. 6 do).
  LW: { kind: 'absolute', get: (a) => a.lw },
  RW: { kind: 'absolute', get: (a) => a.rw },
  LE: { kind: 'absolute', get: (a) => a.le },
  RE: { kind: 'absolute', get: (a) => a.re },
  // Relative trajectories (paper Eq. 3), in metres.
  LRW: { kind: 'relative', get: (a) => sub(a.lw, a.rw) },
  LEW: { kind: 'relative', get: (a) => sub(a.le, a.lw) },
  REW: { kind: 'relative', get: (a) => sub(a.re, a.rw) },
  // Wrist orientation as quaternion components.
  LWO: { kind: 'orientation', get: (a) => continuousQuats(a.lwo) },
  RWO: { kind: 'orientation', get: (a) => continuousQuats(a.rwo) },
};

export const AXES = {
  absolute: ['x', 'y', 'z'],
  relative: ['x', 'y', 'z'],
  orientation: ['w', 'x', 'y', 'z'],
};

/**
 * The components of one family for one ArmTrajectories object: an array (one per axis) of arrays of
 * values, normalised for absolute families. Empty when the trajectory is missing.
 */
export function familyComponents(name, arms) {
  const fam = FAMILIES[name];
  if (!arms) return [];
  const rows = fam.get(arms) || [];
  if (!rows.length) return [];
  return AXES[fam.kind].map((_, k) => {
    const c = column(rows, k);
    return fam.kind === 'absolute' ? minMax(c) : c;
  });
}

/** Resamples a series given at normalised times `ts` onto `grid` by linear interpolation. */
export function resample(ts, values, grid) {
  const out = new Array(grid.length);
  let j = 0;
  for (let i = 0; i < grid.length; i++) {
    const g = grid[i];
    while (j < ts.length - 2 && ts[j + 1] < g) j++;
    if (ts.length === 1) {
      out[i] = values[0];
      continue;
    }
    const t0 = ts[j];
    const t1 = ts[j + 1];
    const f = t1 > t0 ? Math.min(1, Math.max(0, (g - t0) / (t1 - t0))) : 0;
    out[i] = values[j] + f * (values[j + 1] - values[j]);
  }
  return out;
}

/** The joint trajectory as CSV: time, then one column per joint (what `Accept: text/csv` gives). */
export function outcomeCsv(outcome) {
  const lines = [['time', ...outcome.joint_names].join(',')];
  outcome.positions.forEach((row, i) => lines.push([outcome.times[i], ...row].join(',')));
  return lines.join('\n') + '\n';
}

/** Splits joint indices into groups for plotting, by the robot's own naming (l/r arm, l/r hand). */
export function jointGroups(names) {
  // The robot's actuated order is left arm 7, right arm 7, left hand 6, right hand 6; names that do not
  // follow that convention all land in one group.
  const groups = [];
  if (names.length === 26) {
    groups.push({ id: 'left-arm', label: 'Left arm', idx: range(0, 7) });
    groups.push({ id: 'right-arm', label: 'Right arm', idx: range(7, 14) });
    groups.push({ id: 'left-hand', label: 'Left hand', idx: range(14, 20) });
    groups.push({ id: 'right-hand', label: 'Right hand', idx: range(20, 26) });
  } else {
    groups.push({ id: 'all', label: 'All joints', idx: range(0, names.length) });
  }
  return groups;
}

function range(a, b) {
  return Array.from({ length: b - a }, (_, i) => a + i);
}

/** Joint limits by name from the robot document (tolerates the shapes the service may give). */
export function jointLimits(robot) {
  const out = {};
  if (!robot) return out;
  const m = robot.view || robot.geometry || robot;
  const joints = [...(m.actuated || []), ...(robot.actuated || []), ...(m.joints || []), ...(robot.joints || [])];
  for (const j of joints) {
    if (!j || !j.name || j.name in out) continue;
    const lo = j.lower ?? j.limits?.lower ?? j.limit?.lower;
    const hi = j.upper ?? j.limits?.upper ?? j.limit?.upper;
    if (Number.isFinite(lo) && Number.isFinite(hi)) out[j.name] = [lo, hi];
  }
  const names = robot.joint_names;
  const lower = robot.lower || robot.limits?.lower;
  const upper = robot.upper || robot.limits?.upper;
  if (Array.isArray(names) && Array.isArray(lower) && Array.isArray(upper)) {
    names.forEach((n, i) => {
      if (!(n in out) && Number.isFinite(lower[i]) && Number.isFinite(upper[i])) out[n] = [lower[i], upper[i]];
    });
  }
  return out;
}

/** How the similarity block's groups are titled and in which order (core `metrics::Similarity`). */
const SIMILARITY_GROUPS = [
  ['frechet', 'Fréchet distance to the human'],
  ['tracking', 'Tracking error (achieved vs reference)'],
  ['human', 'Deviation from the human (wrist pose, elbow direction)'],
  ['smoothness', 'Smoothness'],
];
const UPPER = new Set(['lw', 'rw', 'le', 're', 'lrw', 'lew', 'rew', 'lwo', 'rwo']);

/**
 * The similarity table: groups of [name, value] rows from a result's `similarity` block
 * ({frechet: {lw, ...}, tracking: {...}, smoothness: {...}}); other numeric members one level deep
 * land in an "other" group, so nothing the engine adds is hidden.
 */
export function similarityGroups(similarity) {
  const groups = [];
  if (!similarity || typeof similarity !== 'object') return groups;
  const known = new Set(SIMILARITY_GROUPS.map(([k]) => k));
  const rowsOf = (obj) =>
    Object.entries(obj || {})
      .filter(([, v]) => typeof v === 'number')
      .map(([k, v]) => [UPPER.has(k) ? k.toUpperCase() : k.replace(/_/g, ' ').replace(/^(lwo|rwo)/, (m) => m.toUpperCase()), v]);
  for (const [key, title] of SIMILARITY_GROUPS) {
    const rows = rowsOf(similarity[key]);
    if (rows.length) groups.push({ key, title, rows });
  }
  const other = [];
  for (const [k, v] of Object.entries(similarity)) {
    if (known.has(k)) continue;
    if (typeof v === 'number') other.push([k, v]);
    else if (v && typeof v === 'object') for (const [name, x] of rowsOf(v)) other.push([`${k} ${name}`, x]);
  }
  if (other.length) groups.push({ key: 'other', title: 'Other', rows: other });
  return groups;
}
