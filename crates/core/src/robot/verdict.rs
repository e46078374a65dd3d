//! The verdict on the robot's real shape: a joint path is collision-free when no checked pair of
//! the links' exact shapes (their collision meshes, or the URDF's primitives where a link has no
//! mesh) intersects at any path point or at configurations between them close enough that no
//! link moves more than a given distance between two checked ones.
//!
//! The fitted proxies enclose the meshes, so a pair whose proxies are apart cannot touch: only
//! pairs whose proxies overlap are tested on the meshes (parry's `TriMesh` BVH, triangle
//! against triangle). Like FCL's mesh-mesh test (what MoveIt validates with), the mesh test
//! looks at the surfaces: a link entirely inside another without crossing its surface is not
//! seen by it.

use super::collision::PairDistance;
use super::triangle::triangle_distance_sq;
use super::{KinState, LinkId, Robot};
use nalgebra::Isometry3;
use parry3d_f64::bounding_volume::BoundingVolume;
use parry3d_f64::query;
use parry3d_f64::shape::TriMesh;
use serde::Serialize;

/// How far (m) the meshes of a pair whose proxies overlap are measured, at most, for the path
/// check's memory: the pair is not measured again until the joints between the two links have
/// moved them this much (or the smaller distance found) relative to each other.
pub const MEMORY_DISTANCE: f64 = 0.002;

/// Per checked pair: its exact distance (capped) and the configuration it was measured at.
type PairMemory = std::collections::HashMap<usize, (f64, Vec<f64>)>;

/// Default for the largest motion of any link point between two checked configurations (m).
pub const DEFAULT_MAX_STEP: f64 = 0.005;
/// Most configurations one path check evaluates per segment; a segment that needs more is cut
/// into this many (the bound is then reported in `max_link_step`).
pub const MAX_CONFIGURATIONS_PER_SEGMENT: usize = 2000;

/// Which geometry decided a verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VerdictGeometry {
    /// The links' collision meshes (and primitives where a link has no mesh).
    Meshes,
    /// The URDF's primitives: this robot has no meshes.
    Primitives,
}

/// The first collision of a path.
#[derive(Debug, Clone, PartialEq)]
pub struct PathCollision {
    pub pair: (LinkId, LinkId),
    /// Segment index (between path points `segment` and `segment + 1`).
    pub segment: usize,
    /// Interpolation parameter in the segment, [0, 1].
    pub at: f64,
}

/// Result of [`Robot::check_path`].
#[derive(Debug, Clone, PartialEq)]
pub struct PathCheck {
    pub geometry: VerdictGeometry,
    /// Segments (or the single point of a one-point path) with an intersection.
    pub colliding_segments: usize,
    pub first_collision: Option<PathCollision>,
    /// Smallest clearance seen (m): over the pairs whose proxies are apart, their distance (a lower
    /// bound of the meshes'); 0 at a collision. Pairs whose proxies overlap but whose meshes do not
    /// intersect count as free without a distance.
    pub min_distance: f64,
    pub min_pair: Option<(LinkId, LinkId)>,
    /// Where, as segment index plus interpolation parameter.
    pub min_at: f64,
    /// Configurations evaluated.
    pub configurations: usize,
    /// The largest bound on a link point's motion between two checked configurations (m).
    pub max_link_step: f64,
}

/// Whether two triangle meshes (placed at `pa`, `pb`) have intersecting triangles: a simultaneous
/// traversal of their BVHs (mesh a's boxes carried into mesh b's frame), then triangle against
/// triangle ([`super::triangle`]) for the leaf pairs whose boxes overlap.
pub fn meshes_intersect(
    pa: &Isometry3<f64>,
    a: &TriMesh,
    pb: &Isometry3<f64>,
    b: &TriMesh,
) -> bool {
    let ab = pb.inv_mul(pa);
    a.bvh()
        .leaf_pairs(b.bvh(), |na, nb| {
            na.aabb().transform_by(&ab).intersects(&nb.aabb())
        })
        .any(|(i, j)| triangle_distance_sq(&placed(a, i, &ab), &corners(b, j)) <= 0.0)
}

/// The distance of two triangle meshes if it is below `tau`, else `tau` (0 when they
/// intersect): a simultaneous traversal of their BVHs over the box pairs closer than `tau`, then
/// triangle against triangle ([`super::triangle`]).
pub fn meshes_distance_below(
    pa: &Isometry3<f64>,
    a: &TriMesh,
    pb: &Isometry3<f64>,
    b: &TriMesh,
    tau: f64,
) -> f64 {
    let ab = pb.inv_mul(pa);
    let best = std::cell::Cell::new(tau);
    let pairs = a.bvh().leaf_pairs(b.bvh(), |na, nb| {
        aabb_distance(&na.aabb().transform_by(&ab), &nb.aabb()) < best.get()
    });
    for (i, j) in pairs {
        let d = triangle_distance_sq(&placed(a, i, &ab), &corners(b, j)).sqrt();
        if d < best.get() {
            best.set(d);
            if d <= 0.0 {
                break;
            }
        }
    }
    best.get()
}

/// Triangle `i` of mesh `m`, its corners carried by `pose`.
fn placed(m: &TriMesh, i: u32, pose: &Isometry3<f64>) -> [nalgebra::Point3<f64>; 3] {
    corners(m, i).map(|p| pose * p)
}

fn corners(m: &TriMesh, i: u32) -> [nalgebra::Point3<f64>; 3] {
    let t = m.triangle(i);
    [t.a, t.b, t.c]
}

fn aabb_distance(
    a: &parry3d_f64::bounding_volume::Aabb,
    b: &parry3d_f64::bounding_volume::Aabb,
) -> f64 {
    let gap = (a.mins - b.maxs)
        .sup(&(b.mins - a.maxs))
        .sup(&nalgebra::Vector3::zeros());
    gap.norm()
}

impl Robot {
    /// Which geometry [`Robot::check_path`] decides on.
    pub fn verdict_geometry(&self) -> VerdictGeometry {
        if self.geom.fitted.iter().any(|&f| f) {
            VerdictGeometry::Meshes
        } else {
            VerdictGeometry::Primitives
        }
    }

    /// Whether links `a` and `b`'s exact shapes intersect (after [`Robot::fk`]).
    pub fn links_intersect_exact(&self, st: &KinState, a: LinkId, b: LinkId) -> bool {
        let (pa, pb) = (&st.poses[a], &st.poses[b]);
        for (ia, sa) in &self.geom.exact[a] {
            for (ib, sb) in &self.geom.exact[b] {
                let (wa, wb): (Isometry3<f64>, Isometry3<f64>) = (pa * ia, pb * ib);
                let hit = match (sa.as_trimesh(), sb.as_trimesh()) {
                    (Some(ma), Some(mb)) => meshes_intersect(&wa, ma, &wb, mb),
                    _ => {
                        query::intersection_test(&wa, sa.as_ref(), &wb, sb.as_ref()).unwrap_or(true)
                    }
                };
                if hit {
                    return true;
                }
            }
        }
        false
    }

    /// Distance of links `a` and `b`'s exact shapes if below `tau`, else `tau` (0 when they
    /// intersect).
    pub fn links_distance_below(&self, st: &KinState, a: LinkId, b: LinkId, tau: f64) -> f64 {
        let (pa, pb) = (&st.poses[a], &st.poses[b]);
        let mut best = tau;
        for (ia, sa) in &self.geom.exact[a] {
            for (ib, sb) in &self.geom.exact[b] {
                let (wa, wb): (Isometry3<f64>, Isometry3<f64>) = (pa * ia, pb * ib);
                let d = match (sa.as_trimesh(), sb.as_trimesh()) {
                    (Some(ma), Some(mb)) => meshes_distance_below(&wa, ma, &wb, mb, best),
                    _ => query::distance(&wa, sa.as_ref(), &wb, sb.as_ref()).unwrap_or(0.0),
                };
                best = best.min(d);
            }
        }
        best
    }

    /// Bound on how much the distance between links `a` and `b` (checked pair `p`) can change
    /// between configurations `q0` and `q` (m): the joints both chains share move them rigidly
    /// together and are left out.
    fn pair_motion_bound(&self, p: usize, a: LinkId, b: LinkId, q0: &[f64], q: &[f64]) -> f64 {
        let k = self.geom.pair_common[p];
        self.link_motion_bound(a, k, q0, q) + self.link_motion_bound(b, k, q0, q)
    }

    /// Bound on how far any point of link `l` moves between configurations `q0` and `q` (m),
    /// leaving out the first `skip` joints of its chain: sum over its chain's joints of the
    /// joint's motion times its reach.
    fn link_motion_bound(&self, l: LinkId, skip: usize, q0: &[f64], q: &[f64]) -> f64 {
        let (s, e) = self.chain_range[l];
        self.chain[(s + skip).min(e)..e]
            .iter()
            .map(|j| {
                (j.mult * (q[j.var] - q0[j.var])).abs() * if j.prismatic { 1.0 } else { j.reach }
            })
            .sum()
    }

    /// The checked pairs whose exact shapes intersect at this configuration (after
    /// [`Robot::fk`]), with the proxies' results for every pair closer than `cutoff` in `pds`.
    pub fn intersecting_pairs(
        &self,
        st: &KinState,
        cutoff: f64,
        pds: &mut Vec<PairDistance>,
        out: &mut Vec<(LinkId, LinkId)>,
    ) {
        out.clear();
        self.distances(st, cutoff.max(1e-12), pds);
        for pd in pds.iter() {
            if pd.distance < 0.0
                && (!self.pair_fitted(pd.a, pd.b) || self.links_intersect_exact(st, pd.a, pd.b))
            {
                out.push((pd.a, pd.b));
            }
        }
    }

    /// Whether the exact shapes of checked pair `pd` intersect at configuration `q`, through a
    /// per-pair memory of the last exact distance: a pair found `d` apart at `q0` cannot touch at
    /// `q` while [`Robot::pair_motion_bound`] from `q0` to `q` stays below `d` (a point's position
    /// depends on the configuration only, so the straight-line bound holds whatever the path), so
    /// the meshes are measured again only once that budget is spent.
    fn pair_intersects_remembered(
        &self,
        st: &KinState,
        q: &[f64],
        pd: &PairDistance,
        memory: &mut PairMemory,
    ) -> bool {
        if let Some((d, q0)) = memory.get(&pd.pair) {
            if self.pair_motion_bound(pd.pair, pd.a, pd.b, q0, q) < *d {
                return false;
            }
        }
        let d = self.links_distance_below(st, pd.a, pd.b, MEMORY_DISTANCE);
        if d > 0.0 {
            memory.insert(pd.pair, (d, q.to_vec()));
            false
        } else {
            memory.remove(&pd.pair);
            true
        }
    }

    /// Whether either link's proxies are fitted to meshes (so its exact shape is the mesh).
    fn pair_fitted(&self, a: LinkId, b: LinkId) -> bool {
        self.geom.fitted[a] || self.geom.fitted[b]
    }

    /// Clearance of one pair from its proxies' result: the proxies' distance when they are
    /// apart (a lower bound of the meshes') or are the exact shapes; else 0 when the meshes
    /// intersect, and infinity when they do not (the meshes' own distance is not computed: a
    /// BVH-against-BVH distance costs milliseconds).
    fn clearance(
        &self,
        st: &KinState,
        q: &[f64],
        pd: &PairDistance,
        memory: &mut PairMemory,
    ) -> f64 {
        if pd.distance >= 0.0 || !self.pair_fitted(pd.a, pd.b) {
            pd.distance
        } else if self.pair_intersects_remembered(st, q, pd, memory) {
            0.0
        } else {
            f64::INFINITY
        }
    }

    /// Bound on how far any point of any link moves along the straight segment `qa`-`qb` (m).
    pub fn segment_motion_bound(&self, qa: &[f64], qb: &[f64]) -> f64 {
        (0..self.kin.len())
            .filter(|&l| self.geom.link_reach[l] > 0.0)
            .map(|l| self.link_motion_bound(l, 0, qa, qb))
            .fold(0.0, f64::max)
    }

    /// The verdict of a joint path (`positions` point-major, `dof()` per point): every path
    /// point, and between consecutive points enough evenly spaced configurations that no link
    /// point moves more than `max_step` (by the motion bound of [`Robot::segment_motion_bound`])
    /// between two checked ones. A segment's check stops at its first collision. Non-finite
    /// positions are reported colliding at their segment.
    pub fn check_path(&self, positions: &[f64], max_step: f64) -> PathCheck {
        let dof = self.dof();
        assert_eq!(
            positions.len() % dof.max(1),
            0,
            "check_path: positions length"
        );
        let n = positions.len() / dof;
        let max_step = if max_step.is_finite() && max_step > 0.0 {
            max_step
        } else {
            DEFAULT_MAX_STEP
        };
        let mut res = PathCheck {
            geometry: self.verdict_geometry(),
            colliding_segments: 0,
            first_collision: None,
            min_distance: f64::INFINITY,
            min_pair: None,
            min_at: 0.0,
            configurations: 0,
            max_link_step: 0.0,
        };
        let mut st = self.new_state();
        let mut q = vec![0.0; dof];
        let mut pds = Vec::new();
        let mut memory = PairMemory::new();
        let segments = n.saturating_sub(1).max(usize::from(n == 1));
        for k in 0..segments {
            let qa = &positions[k * dof..(k + 1) * dof];
            let qb = if n == 1 {
                qa
            } else {
                &positions[(k + 1) * dof..(k + 2) * dof]
            };
            if !qa.iter().chain(qb).all(|x| x.is_finite()) {
                res.colliding_segments += 1;
                res.first_collision.get_or_insert(PathCollision {
                    pair: (0, 0),
                    segment: k,
                    at: 0.0,
                });
                continue;
            }
            let bound = self.segment_motion_bound(qa, qb);
            let steps =
                ((bound / max_step).ceil() as usize).clamp(1, MAX_CONFIGURATIONS_PER_SEGMENT);
            res.max_link_step = res.max_link_step.max(bound / steps as f64);
            // The segment's first configuration is the previous segment's last: checked once.
            let first = if k == 0 { 0 } else { 1 };
            let mut hit = false;
            for i in first..=steps {
                let s = i as f64 / steps as f64;
                for j in 0..dof {
                    q[j] = qa[j] + s * (qb[j] - qa[j]);
                }
                self.fk(&q, &mut st);
                res.configurations += 1;
                // Pairs closer than the clearance so far matter (and every overlapping one).
                self.distances(&st, res.min_distance.max(1e-9), &mut pds);
                for pd in &pds {
                    let c = self.clearance(&st, &q, pd, &mut memory);
                    let colliding =
                        pd.distance < 0.0 && (!self.pair_fitted(pd.a, pd.b) || c <= 0.0);
                    if c < res.min_distance {
                        res.min_distance = c;
                        res.min_pair = Some((pd.a, pd.b));
                        res.min_at = k as f64 + s;
                    }
                    if colliding {
                        // The segment collides: nothing more to learn from it (its clearance is 0).
                        hit = true;
                        res.first_collision.get_or_insert(PathCollision {
                            pair: (pd.a, pd.b),
                            segment: k,
                            at: s,
                        });
                        break;
                    }
                }
                if n == 1 || hit {
                    break;
                }
            }
            if hit {
                res.colliding_segments += 1;
            }
        }
        res
    }
}
