// Forward kinematics of the robot model the service serves (`GET /v1/robots/{id}`: every URDF joint
// with parent, child, origin, axis, driving variable and coupling), used to pose the collision
// primitives when a result carries no link poses of its own. The poses are checked against the
// server's own forward kinematics: the result's achieved wrists and elbows must lie on link origins
// (see `checkAgainst`); the page draws the links only when they do.
//
// Poses are [x, y, z, qw, qx, qy, qz] in the robot's base frame, as the robot model writes them.

/** The parts of a robot document that describe the model (top level, or under `view`/`geometry`). */
export function robotModel(doc) {
  if (!doc) return null;
  for (const m of [doc, doc.view, doc.geometry, doc.model]) {
    if (m && Array.isArray(m.links) && Array.isArray(m.joints)) return m;
  }
  return null;
}

const qmul = (a, b) => [
  a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
  a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
  a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
  a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
];

/** Rotates v by the unit quaternion q = [w, x, y, z]. */
function qrot(q, v) {
  const [w, x, y, z] = q;
  // t = 2 (q_vec x v); v' = v + w t + q_vec x t
  const tx = 2 * (y * v[2] - z * v[1]);
  const ty = 2 * (z * v[0] - x * v[2]);
  const tz = 2 * (x * v[1] - y * v[0]);
  return [v[0] + w * tx + (y * tz - z * ty), v[1] + w * ty + (z * tx - x * tz), v[2] + w * tz + (x * ty - y * tx)];
}

/** a ∘ b for poses {p, q}. */
function compose(a, b) {
  const r = qrot(a.q, b.p);
  return { p: [a.p[0] + r[0], a.p[1] + r[1], a.p[2] + r[2]], q: qmul(a.q, b.q) };
}

function inverse(a) {
  const qi = [a.q[0], -a.q[1], -a.q[2], -a.q[3]];
  const p = qrot(qi, a.p);
  return { p: [-p[0], -p[1], -p[2]], q: qi };
}

const pose = (a) => ({ p: [a[0], a[1], a[2]], q: [a[3], a[4], a[5], a[6]] });
const IDENTITY = { p: [0, 0, 0], q: [1, 0, 0, 0] };

/** The motion of one joint at value v. */
function jointMotion(type, axis, v) {
  if (type === 'revolute' || type === 'continuous') {
    const s = Math.sin(v / 2);
    return { p: [0, 0, 0], q: [Math.cos(v / 2), axis[0] * s, axis[1] * s, axis[2] * s] };
  }
  if (type === 'prismatic') return { p: [axis[0] * v, axis[1] * v, axis[2] * v], q: [1, 0, 0, 0] };
  return IDENTITY;
}

/**
 * A posing function for the model: `(row, jointNames) -> [pose7 per link]` in the order of
 * `model.links`, relative to `model.base_link` (or the tree's root). Returns null when the model
 * lacks what forward kinematics needs.
 */
export function makeFk(model) {
  if (!model) return null;
  const linkIndex = new Map(model.links.map((l, i) => [l.name, i]));
  const byChild = new Map();
  for (const j of model.joints) {
    if (!j || !linkIndex.has(j.child) || !linkIndex.has(j.parent) || !Array.isArray(j.origin) || j.origin.length !== 7) return null;
    byChild.set(j.child, j);
  }
  // Links in an order where every parent comes before its children.
  const order = [];
  const seen = new Set();
  const visit = (name, depth) => {
    if (seen.has(name) || depth > 1000) return;
    const j = byChild.get(name);
    if (j) visit(j.parent, depth + 1);
    seen.add(name);
    order.push(name);
  };
  for (const l of model.links) visit(l.name, 0);
  const actuated = (model.actuated || []).map((a) => a.name);
  const base = model.base_link && linkIndex.has(model.base_link) ? model.base_link : null;

  return (row, jointNames) => {
    const col = new Map(jointNames.map((n, i) => [n, i]));
    const q = (variable) => {
      const name = actuated[variable];
      const c = name !== undefined ? col.get(name) : undefined;
      return c === undefined ? 0 : row[c];
    };
    const T = new Map();
    for (const name of order) {
      const j = byChild.get(name);
      if (!j) {
        T.set(name, IDENTITY);
        continue;
      }
      let v = 0;
      if (j.variable !== undefined && j.variable !== null) v = (j.multiplier ?? 1) * q(j.variable) + (j.offset ?? 0);
      const axis = j.axis || [0, 0, 1];
      T.set(name, compose(compose(T.get(j.parent), pose(j.origin)), jointMotion(j.type, axis, v)));
    }
    const toBase = base ? inverse(T.get(base)) : IDENTITY;
    return model.links.map((l) => {
      const t = compose(toBase, T.get(l.name));
      return [...t.p, ...t.q];
    });
  };
}

/**
 * How far the posed model is from the server's own forward kinematics: for every path point and
 * every tracked point of the result (achieved LW, RW, LE, RE), the distance to the nearest link
 * origin; returns the largest (m), or NaN when there is nothing to compare.
 */
export function checkAgainst(linkPoses, achieved) {
  let worst = NaN;
  for (const key of ['lw', 'rw', 'le', 're']) {
    const pts = achieved?.[key] || [];
    pts.forEach((p, i) => {
      const poses = linkPoses[i];
      if (!poses) return;
      let best = Infinity;
      for (const lp of poses) {
        const d = Math.hypot(lp[0] - p[0], lp[1] - p[1], lp[2] - p[2]);
        if (d < best) best = d;
      }
      if (!(best <= worst)) worst = best;
    });
  }
  return worst;
}
