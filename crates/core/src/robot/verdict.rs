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
use parry3d_f64::shape::{ConvexPolyhedron, TriMesh};
use serde::Serialize;

/// How far (m) the meshes of a pair whose proxies overlap are measured, at most, for the path
/// check's memory: the pair is not measured again until the joints between the two links have
/// moved them this much (or the smaller distance found) relative to each other.
pub const MEMORY_DISTANCE: f64 = 0.002;

/// How far (m) the convex pieces of a pair whose proxies overlap are measured, at most, for the
/// path check's memory (a piece query is cheap, so farther than [`MEMORY_DISTANCE`]).
pub const PIECES_REACH: f64 = 0.02;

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
    /// Smallest clearance measured (m), a lower bound of the meshes' distance where it was
    /// measured: per near pair, at the configurations where it was measured, the larger of its
    /// proxies' distance and its convex pieces' (or, where pieces touch, its triangles' distance,
    /// up to [`MEMORY_DISTANCE`]); 0 at a collision.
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

/// Convex pieces enclosing a mesh's surface, with their boxes (for
/// [`super::collision::Geometry::pieces`]): the triangles split at the median of their centroids
/// along the longest axis until a group has at most `max(MIN_PIECE_TRIANGLES, n / max_pieces)`
/// triangles, each group's piece the convex hull of its corners (a flat group thickened by
/// [`super::fit::FLAT_PATCH_OFFSET`]). None at all if any hull cannot be built, so that no part of
/// the surface is left uncovered (the verdict then tests that link's triangles directly).
pub(crate) fn mesh_pieces(m: &super::mesh::LinkMesh, max_pieces: usize) -> Vec<Piece> {
    let leaf = MIN_PIECE_TRIANGLES.max(m.triangles.len().div_ceil(max_pieces.max(1)));
    let centroids: Vec<nalgebra::Vector3<f64>> = m
        .triangles
        .iter()
        .map(|t| {
            t.iter().fold(nalgebra::Vector3::zeros(), |a, &i| {
                a + m.vertices[i as usize].coords
            }) / 3.0
        })
        .collect();
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut stack = vec![(0..m.triangles.len()).collect::<Vec<usize>>()];
    while let Some(mut g) = stack.pop() {
        if g.len() <= leaf {
            groups.push(g);
            continue;
        }
        let lo = g
            .iter()
            .fold(nalgebra::Vector3::repeat(f64::INFINITY), |a, &t| {
                a.inf(&centroids[t])
            });
        let hi = g
            .iter()
            .fold(nalgebra::Vector3::repeat(f64::NEG_INFINITY), |a, &t| {
                a.sup(&centroids[t])
            });
        let axis = (hi - lo).imax();
        let mid = g.len() / 2;
        g.select_nth_unstable_by(mid, |&x, &y| {
            centroids[x][axis].total_cmp(&centroids[y][axis])
        });
        let right = g.split_off(mid);
        stack.push(g);
        stack.push(right);
    }
    let pieces: Option<Vec<_>> = groups
        .iter()
        .map(|g| {
            let mut ids: Vec<u32> = g.iter().flat_map(|&t| m.triangles[t]).collect();
            ids.sort_unstable();
            ids.dedup();
            let pts: Vec<_> = ids.iter().map(|&i| m.vertices[i as usize]).collect();
            let hull = ConvexPolyhedron::from_convex_hull(&super::fit::thicken(&pts))?;
            let id = Isometry3::identity();
            let slack = pts
                .iter()
                .map(|p| parry3d_f64::query::PointQuery::distance_to_point(&hull, &id, p, true))
                .fold(0.0, f64::max);
            Some(Piece {
                aabb: hull.local_aabb(),
                hull,
                slack,
            })
        })
        .collect();
    pieces.unwrap_or_default()
}

/// A convex piece of a link's surface (link frame).
#[derive(Debug, Clone)]
pub(crate) struct Piece {
    /// The hull's box, for pruning piece pairs.
    pub aabb: parry3d_f64::bounding_volume::Aabb,
    pub hull: ConvexPolyhedron,
    /// How far its own points lie outside the hull at most (m): parry's hull drops points all but
    /// on a face (tens of micrometres on the built-in meshes); taken off its distances.
    pub slack: f64,
}

/// The fewest triangles a piece of [`mesh_pieces`] is made of (fewer pieces per link are not
/// worth their boxes).
pub const MIN_PIECE_TRIANGLES: usize = 32;

/// A lower bound of the distance of two links' surfaces from their convex pieces (placed at
/// `pa`, `pb`), if below `tau`, else `tau`; 0 when two pieces touch.
fn pieces_distance_below(
    pa: &Isometry3<f64>,
    a: &[Piece],
    pb: &Isometry3<f64>,
    b: &[Piece],
    tau: f64,
) -> f64 {
    let ab = pb.inv_mul(pa);
    let boxes: Vec<_> = a.iter().map(|p| p.aabb.transform_by(&ab)).collect();
    let id = Isometry3::identity();
    let mut best = tau;
    // Only pieces near the other link's box as a whole take part.
    let (Some(ua), Some(ub)) = (
        union_box(boxes.iter().copied()),
        union_box(b.iter().map(|p| p.aabb)),
    ) else {
        return best;
    };
    let near_a: Vec<usize> = (0..a.len())
        .filter(|&i| aabb_distance(&boxes[i], &ub) < best)
        .collect();
    let near_b: Vec<usize> = (0..b.len())
        .filter(|&j| aabb_distance(&b[j].aabb, &ua) < best)
        .collect();
    let mut cand: Vec<(f64, usize, usize)> = Vec::new();
    for &j in &near_b {
        for &i in &near_a {
            let d = aabb_distance(&boxes[i], &b[j].aabb);
            if d < best {
                cand.push((d, i, j));
            }
        }
    }
    // Piece pairs in order of their boxes' distance, so the first GJK queries lower `best` and
    // the rest are pruned by their boxes.
    let piece_distance = |i: usize, j: usize| {
        query::distance(&ab, &a[i].hull, &id, &b[j].hull).unwrap_or(0.0) - a[i].slack - b[j].slack
    };
    // The closest boxes first: where pieces touch (the near pairs this is asked about most), that
    // settles it without sorting.
    let Some(&(_, i0, j0)) = cand.iter().min_by(|x, y| x.0.total_cmp(&y.0)) else {
        return best;
    };
    best = best.min(piece_distance(i0, j0));
    if best <= 0.0 {
        return 0.0;
    }
    cand.retain(|c| c.0 < best);
    cand.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
    for (d, i, j) in cand {
        if d >= best {
            break;
        }
        let e = piece_distance(i, j);
        if e < best {
            best = e;
            if e <= 0.0 {
                return 0.0;
            }
        }
    }
    best
}

/// Triangle `i` of mesh `m`, its corners carried by `pose`.
fn placed(m: &TriMesh, i: u32, pose: &Isometry3<f64>) -> [nalgebra::Point3<f64>; 3] {
    corners(m, i).map(|p| pose * p)
}

fn corners(m: &TriMesh, i: u32) -> [nalgebra::Point3<f64>; 3] {
    let t = m.triangle(i);
    [t.a, t.b, t.c]
}

/// The box enclosing `boxes` (None if there are none).
fn union_box(
    mut boxes: impl Iterator<Item = parry3d_f64::bounding_volume::Aabb>,
) -> Option<parry3d_f64::bounding_volume::Aabb> {
    let first = boxes.next()?;
    Some(boxes.fold(first, |u, bx| u.merged(&bx)))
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

    /// A lower bound of the distance of links `a` and `b`'s exact shapes if below `tau`, else
    /// `tau` (0 when they intersect): their convex pieces' distance where the pieces are apart,
    /// else [`Robot::links_distance_below`].
    pub fn links_distance_lower_bound(&self, st: &KinState, a: LinkId, b: LinkId, tau: f64) -> f64 {
        let (ga, gb) = (&self.geom.pieces[a], &self.geom.pieces[b]);
        if !ga.is_empty() && !gb.is_empty() {
            let d = pieces_distance_below(&st.poses[a], ga, &st.poses[b], gb, tau);
            if d > 0.0 {
                return d;
            }
        }
        self.links_distance_below(st, a, b, tau)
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

    /// A lower bound of the exact shapes' distance of checked pair `pd` at configuration `q`, 0
    /// exactly when they intersect, through a per-pair memory: a pair found `d` apart at `q0` is
    /// at least `d - b` apart at `q` while [`Robot::pair_motion_bound`] `b` from `q0` to `q` stays
    /// below `d` (a point's position depends on the configuration only, so the straight-line
    /// bound holds whatever the path); once that budget is spent the pair is measured again: its
    /// convex pieces first (cheap, up to [`PIECES_REACH`]), its triangles only where pieces
    /// touch (up to [`MEMORY_DISTANCE`]). Says whether it measured.
    fn pair_distance_remembered(
        &self,
        st: &KinState,
        q: &[f64],
        pd: &PairDistance,
        memory: &mut PairMemory,
    ) -> (f64, bool) {
        if let Some((d, q0)) = memory.get(&pd.pair) {
            let b = self.pair_motion_bound(pd.pair, pd.a, pd.b, q0, q);
            if b < *d {
                return (*d - b, false);
            }
        }
        let (ga, gb) = (&self.geom.pieces[pd.a], &self.geom.pieces[pd.b]);
        let mut d = 0.0;
        if !ga.is_empty() && !gb.is_empty() {
            d = pieces_distance_below(&st.poses[pd.a], ga, &st.poses[pd.b], gb, PIECES_REACH);
        }
        if d <= 0.0 {
            d = self.links_distance_below(st, pd.a, pd.b, MEMORY_DISTANCE);
        }
        if d > 0.0 {
            memory.insert(pd.pair, (d, q.to_vec()));
        } else {
            memory.remove(&pd.pair);
        }
        (d, true)
    }

    /// Whether either link's proxies are fitted to meshes (so its exact shape is the mesh).
    pub(crate) fn pair_fitted(&self, a: LinkId, b: LinkId) -> bool {
        self.geom.fitted[a] || self.geom.fitted[b]
    }

    /// Clearance of one pair (a lower bound of its exact shapes' distance, 0 when they
    /// intersect): the proxies' distance where the proxies are the exact shapes; else, where
    /// [`Robot::pair_distance_remembered`] measured the pair here, the larger of the proxies'
    /// distance and that measure; infinity where the memory proves it apart without a measure.
    fn clearance(
        &self,
        st: &KinState,
        q: &[f64],
        pd: &PairDistance,
        memory: &mut PairMemory,
    ) -> f64 {
        if !self.pair_fitted(pd.a, pd.b) {
            return pd.distance;
        }
        match self.pair_distance_remembered(st, q, pd, memory) {
            (d, true) => pd.distance.max(d),
            // Proven apart by the memory (by at least the remembered distance less the motion
            // since, a bound that shrinks to 0 before the next measure: not a clearance).
            (d, false) if d > 0.0 => f64::INFINITY,
            _ => 0.0,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::XorShift;
    use parry3d_f64::query::PointQuery;

    /// Guards the pieces' enclosure: every corner and centroid of every triangle of every built-in
    /// link mesh lies in one of the link's convex pieces (a point outside would be a part of the
    /// surface the verdict's first test does not see).
    #[test]
    fn every_links_pieces_enclose_its_mesh() {
        // Corners suffice: the points within a distance of a convex piece form a convex set, so a
        // triangle whose corners are within a piece's slack of it lies within that slack of it.
        let robot = Robot::builtin("yumi-inspire").unwrap();
        let (mut with_pieces, mut worst) = (0, 0.0f64);
        let id = Isometry3::identity();
        for l in 0..robot.link_names().len() {
            let (Some(m), pieces) = (robot.link_mesh(l), &robot.geom.pieces[l]) else {
                continue;
            };
            if pieces.is_empty() {
                continue;
            }
            with_pieces += 1;
            for t in &m.triangles {
                let within = |i: u32| {
                    pieces.iter().any(|p| {
                        p.hull.distance_to_point(&id, &m.vertices[i as usize], true) <= p.slack
                    })
                };
                assert!(
                    t.iter().all(|&i| within(i)),
                    "{}: a corner outside every piece",
                    robot.link_names()[l]
                );
            }
            worst = pieces.iter().map(|p| p.slack).fold(worst, f64::max);
        }
        eprintln!("{with_pieces} links with pieces; largest slack {worst:e} m");
        assert!(worst < 1e-3, "a piece's slack is {worst} m");
        assert!(with_pieces >= 30, "only {with_pieces} links have pieces");
    }

    /// Guards the verdict's first test: with or without the pieces, the same paths collide at
    /// the same place (the pieces only spare triangle tests).
    #[test]
    fn pieces_do_not_change_the_verdict() {
        let robot = Robot::builtin("yumi-inspire").unwrap();
        let mut bare = robot.clone();
        bare.geom.pieces = vec![Vec::new(); robot.link_names().len()];
        let mut rng = XorShift(7);
        let home = robot.home();
        let (mut colliding, mut free) = (0, 0);
        for k in 0..12 {
            // Five points wandering from home: the arms by up to 0.3 rad a step, and every other
            // path the fingers too.
            let mut path = Vec::new();
            let mut q = home.clone();
            for _ in 0..5 {
                for (j, x) in q.iter_mut().enumerate() {
                    let step = if j < 14 {
                        0.6
                    } else if k % 2 == 1 {
                        0.4
                    } else {
                        0.0
                    };
                    *x = (*x + step * (rng.uniform() - 0.5))
                        .clamp(robot.lower()[j], robot.upper()[j]);
                }
                path.extend_from_slice(&q);
            }
            let (a, b) = (
                robot.check_path(&path, DEFAULT_MAX_STEP),
                bare.check_path(&path, DEFAULT_MAX_STEP),
            );
            assert_eq!(a.colliding_segments, b.colliding_segments);
            assert_eq!(a.first_collision, b.first_collision);
            if a.colliding_segments > 0 {
                colliding += 1;
            } else {
                free += 1;
            }
        }
        assert!(
            colliding > 0 && free > 0,
            "{colliding} colliding, {free} free paths"
        );
    }
}
