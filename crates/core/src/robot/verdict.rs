//! The verdict on the robot's real shape: a joint path is collision-free when no checked pair of
//! the links' exact shapes (their collision meshes, or the URDF's primitives where a link has no
//! mesh) intersects at any path point or at configurations between them close enough that no
//! link moves more than a given distance between two checked ones.
//!
//! The fitted proxies enclose the meshes, so a pair whose proxies are apart cannot touch: only
//! pairs whose proxies overlap are tested on the meshes, first on their convex pieces
//! ([`mesh_pieces`]; GJK, through a tree of the pieces' boxes). A mesh made of closed convex
//! parts (the built-in hands' cell hulls, YuMi's coarse links 1 to 5) is those parts, tested as
//! solids: a part entirely inside another link's part collides. Any other mesh is tested like
//! FCL's mesh-mesh test (what MoveIt validates with), on its surface: where its enclosing pieces
//! touch, triangle against triangle (parry's `TriMesh` BVH), and a link entirely inside it
//! without crossing its surface is not seen.
//!
//! Along a path, each segment first keeps the pairs whose proxies could come closer than the
//! clearance so far within it ([`Robot::pair_motion_bound`]); each of those is looked at again
//! only once the joints between its links have moved enough to use up the distance last found
//! (its pieces', or its proxies' where those were farther apart than the clearance so far), and
//! the kinematics are computed only at configurations where some pair is looked at. Two pieces'
//! GJK stops as soon as a direction separates them by more than the closest pieces found.

use super::collision::PairDistance;
use super::triangle::triangle_distance_sq;
use super::{KinState, LinkId, Robot};
use nalgebra::Isometry3;
use parry3d_f64::bounding_volume::BoundingVolume;
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy};
use parry3d_f64::query;
use parry3d_f64::shape::{SupportMap, TriMesh};
use serde::Serialize;

/// How far (m) the meshes of a pair whose proxies overlap are measured, at most, for the path
/// check's memory: the pair is not measured again until the joints between the two links have
/// moved them this much (or the smaller distance found) relative to each other.
pub const MEMORY_DISTANCE: f64 = 0.002;

/// How far (m) the convex pieces of a pair whose proxies overlap are measured, at most, for the
/// path check's memory (a piece query is cheap, so farther than [`MEMORY_DISTANCE`]).
pub const PIECES_REACH: f64 = 0.02;

/// Per checked pair, what the path check last learnt of it: a lower bound of its exact shapes'
/// distance and the configuration it holds at (from the pair's measure, or from its proxies,
/// which enclose the shapes), and the pair of convex pieces found closest at its last measure
/// (measured first next time).
struct PairMemory {
    /// Per pair: the lower bound (m); negative where nothing is known.
    apart: Vec<f64>,
    /// Per pair, `dof` values: the configuration `apart` holds at.
    at: Vec<f64>,
    closest: Vec<Option<(u32, u32)>>,
    dof: usize,
}

impl PairMemory {
    fn new(pairs: usize, dof: usize) -> PairMemory {
        PairMemory {
            apart: vec![-1.0; pairs],
            at: vec![0.0; pairs * dof],
            closest: vec![None; pairs],
            dof,
        }
    }

    fn remember(&mut self, pair: usize, apart: f64, q: &[f64]) {
        self.apart[pair] = apart;
        self.at[pair * self.dof..(pair + 1) * self.dof].copy_from_slice(q);
    }

    fn forget(&mut self, pair: usize) {
        self.apart[pair] = -1.0;
    }
}

/// How far (m) the proxies of a pair are measured, at most, for the path check's memory (a pair
/// whose proxies are farther apart than the clearance so far is not measured, and is not looked
/// at again until its links have moved this much, or the smaller distance found, relative to each
/// other).
pub const PROXIES_REACH: f64 = 0.05;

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
    /// measured: per near pair, at the configurations where it was measured (its proxies closer
    /// than the clearance so far, and not proven apart since its last measure), the larger of its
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

/// A link's convex pieces, for the verdict's first test (for
/// [`super::collision::Geometry::pieces`]). Where the mesh is a union of closed convex parts
/// ([`super::mesh::LinkMesh::convex_parts`]: the built-in hands' cell hulls, YuMi's coarse links 1
/// to 5), the pieces are those parts' hulls and are the link's shape ([`LinkPieces::solid`]).
/// Otherwise they enclose its surface: the triangles split at the median of their centroids along
/// the longest axis until a group has at most `max(MIN_PIECE_TRIANGLES, n / max_pieces)`
/// triangles, each group's piece the convex hull of its corners. A flat group is thickened by
/// [`super::fit::FLAT_PATCH_OFFSET`]. No pieces at all if any hull cannot be built, so that no
/// part of the surface is left uncovered (the verdict then tests that link's triangles directly).
pub(crate) fn mesh_pieces(m: &super::mesh::LinkMesh, max_pieces: usize) -> LinkPieces {
    let (groups, solid) = match m.convex_parts(CONVEX_PART_TOLERANCE) {
        Some(parts) => (
            parts
                .into_iter()
                .map(|r| r.collect::<Vec<usize>>())
                .collect(),
            true,
        ),
        None => (median_groups(m, max_pieces), false),
    };
    let pieces: Option<Vec<_>> = groups
        .iter()
        .map(|g| Piece::enclosing(&super::fit::used_vertices(m, g)))
        .collect();
    let list = pieces.unwrap_or_default();
    let boxes: Vec<_> = list.iter().map(|p| p.aabb).collect();
    LinkPieces {
        bvh: Bvh::from_leaves(BvhBuildStrategy::Binned, &boxes),
        solid: solid && !list.is_empty(),
        list,
    }
}

/// See [`Piece::large`].
pub const LARGE_PIECE_CORNERS: usize = 256;

/// How much larger than a closed part of a mesh its convex hull may be (relative volume) for the
/// part to count as convex.
pub const CONVEX_PART_TOLERANCE: f64 = 1e-3;

/// The triangles of `m` split at the median of their centroids along the longest axis until a
/// group has at most `max(MIN_PIECE_TRIANGLES, n / max_pieces)` triangles.
fn median_groups(m: &super::mesh::LinkMesh, max_pieces: usize) -> Vec<Vec<usize>> {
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
    groups
}

/// A link's convex pieces (link frame; [`mesh_pieces`]).
#[derive(Debug, Clone, Default)]
pub(crate) struct LinkPieces {
    pub list: Vec<Piece>,
    /// The pieces are the link's shape (its mesh is the union of their surfaces): a distance of
    /// pieces is then the shapes' distance, and touching pieces are a collision. Otherwise they
    /// only enclose the mesh's surface, and where they touch its triangles decide.
    pub solid: bool,
    /// The pieces' boxes in a tree (leaf `i` is piece `i`), so a pair of links with hundreds of
    /// pieces (the palm has a thousand) visits only the piece pairs near each other.
    pub bvh: Bvh,
}

impl LinkPieces {
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// Every piece's hull corners (link frame), each with the piece's slack (its mesh points
    /// lie within that distance of the hull).
    pub fn corners(&self) -> impl Iterator<Item = (nalgebra::Point3<f64>, f64)> + '_ {
        self.list
            .iter()
            .flat_map(|p| p.points.iter().map(move |c| (*c, p.slack)))
    }
}

/// A convex piece of a link (link frame).
#[derive(Debug, Clone)]
pub(crate) struct Piece {
    /// The hull's box, for pruning piece pairs.
    pub aabb: parry3d_f64::bounding_volume::Aabb,
    /// The hull's corners.
    points: Vec<nalgebra::Point3<f64>>,
    /// For a hull of many corners ([`Piece::large`]; YuMi's links are convex parts of thousands,
    /// and a scan of them all made each GJK query slow): per corner `i`, its neighbours along the
    /// hull's edges are `adjacent[first[i]..first[i + 1]]`, and the support point is found by
    /// climbing along edges from the corner [`CUBE_MAP`] gives for the direction. Empty for a
    /// small hull (scanned).
    first: Vec<u32>,
    adjacent: Vec<u32>,
    starts: Vec<u32>,
    /// How far its own points lie outside the hull at most (m): the hull drops points all but on
    /// a face (tens of micrometres on the built-in meshes); taken off its distances.
    pub slack: f64,
}

impl Piece {
    /// The convex hull of `pts` (thickened by [`super::fit::FLAT_PATCH_OFFSET`] where flat; a
    /// small box around each point where they collapse to a segment or a point, as slivers of
    /// f32 corners do). None if no hull can be built.
    fn enclosing(pts: &[nalgebra::Point3<f64>]) -> Option<Piece> {
        use parry3d_f64::transformation::try_convex_hull;
        let (points, triangles) = try_convex_hull(&super::fit::thicken(pts))
            .ok()
            .filter(|(v, _)| v.len() >= 4)
            .or_else(|| {
                let e = super::fit::FLAT_PATCH_OFFSET;
                let corners: Vec<_> = pts
                    .iter()
                    .flat_map(|p| {
                        (0..8).map(move |k| {
                            let s = |bit: i32| if k & bit == 0 { -e } else { e };
                            p + nalgebra::Vector3::new(s(1), s(2), s(4))
                        })
                    })
                    .collect();
                try_convex_hull(&corners).ok().filter(|(v, _)| v.len() >= 4)
            })?;
        let (mut first, mut adjacent, mut starts) = (Vec::new(), Vec::new(), Vec::new());
        if points.len() >= LARGE_PIECE_CORNERS {
            let mut edges: Vec<(u32, u32)> = triangles
                .iter()
                .flat_map(|t| {
                    (0..3).flat_map(move |e| [(t[e], t[(e + 1) % 3]), (t[(e + 1) % 3], t[e])])
                })
                .collect();
            edges.sort_unstable();
            edges.dedup();
            first = vec![0u32; points.len() + 1];
            for &(a, _) in &edges {
                first[a as usize + 1] += 1;
            }
            for i in 0..points.len() {
                first[i + 1] += first[i];
            }
            adjacent = edges.iter().map(|&(_, b)| b).collect();
            starts = (0..6 * CUBE_MAP * CUBE_MAP)
                .map(|cell| {
                    let d = cube_map_direction(cell);
                    (0..points.len())
                        .max_by(|&x, &y| {
                            points[x]
                                .coords
                                .dot(&d)
                                .total_cmp(&points[y].coords.dot(&d))
                        })
                        .unwrap_or(0) as u32
                })
                .collect();
        }
        let mut piece = Piece {
            aabb: parry3d_f64::bounding_volume::Aabb::from_points(points.iter().copied()),
            points,
            first,
            adjacent,
            starts,
            slack: 0.0,
        };
        piece.slack = pts
            .iter()
            .map(|p| piece.distance_to_point(p))
            .fold(0.0, f64::max);
        Some(piece)
    }

    /// Whether the hull has so many corners ([`LARGE_PIECE_CORNERS`]) that a query against a
    /// group of pieces is worth a test of the hull against the group's box.
    fn large(&self) -> bool {
        self.points.len() >= LARGE_PIECE_CORNERS
    }

    /// Distance of point `p` to the hull (0 inside).
    pub fn distance_to_point(&self, p: &nalgebra::Point3<f64>) -> f64 {
        // The hull placed in the frame of a ball of radius 0 at `p`.
        let ball = parry3d_f64::shape::Ball::new(0.0);
        query::details::distance_support_map_support_map(
            &Isometry3::translation(-p.x, -p.y, -p.z),
            &ball,
            self,
        )
    }
}

impl SupportMap for Piece {
    fn local_support_point(&self, dir: &nalgebra::Vector3<f64>) -> nalgebra::Point3<f64> {
        let dot = |i: u32| self.points[i as usize].coords.dot(dir);
        if self.starts.is_empty() {
            return parry3d_f64::utils::point_cloud_support_point(dir, &self.points);
        }
        let mut at = self.starts[cube_map_cell(dir)];
        let mut best = dot(at);
        // A corner no neighbour of which is farther along `dir` is the farthest of all (the
        // hull is convex).
        loop {
            let here = at;
            let range = self.first[here as usize] as usize..self.first[here as usize + 1] as usize;
            for &n in &self.adjacent[range] {
                let d = dot(n);
                if d > best {
                    (at, best) = (n, d);
                }
            }
            if at == here {
                return self.points[at as usize];
            }
        }
    }
}

/// Cells per side of each face of the cube map of directions of [`Piece`]'s climb.
const CUBE_MAP: usize = 8;

/// The cube-map cell of direction `d`: the face of its largest component, then a grid on it.
fn cube_map_cell(d: &nalgebra::Vector3<f64>) -> usize {
    let axis = d.iamax();
    let m = d[axis];
    if m == 0.0 {
        return 0;
    }
    let face = 2 * axis + usize::from(m < 0.0);
    let (u, v) = (d[(axis + 1) % 3] / m.abs(), d[(axis + 2) % 3] / m.abs());
    let cell = |x: f64| (((x + 1.0) * 0.5 * CUBE_MAP as f64) as usize).min(CUBE_MAP - 1);
    (face * CUBE_MAP + cell(u)) * CUBE_MAP + cell(v)
}

/// The direction through the centre of cube-map cell `cell` ([`cube_map_cell`]'s inverse).
fn cube_map_direction(cell: usize) -> nalgebra::Vector3<f64> {
    let (face, rest) = (cell / (CUBE_MAP * CUBE_MAP), cell % (CUBE_MAP * CUBE_MAP));
    let centre = |i: usize| (i as f64 + 0.5) / CUBE_MAP as f64 * 2.0 - 1.0;
    let (axis, sign) = (face / 2, if face % 2 == 0 { 1.0 } else { -1.0 });
    let mut d = nalgebra::Vector3::zeros();
    d[axis] = sign;
    d[(axis + 1) % 3] = centre(rest / CUBE_MAP);
    d[(axis + 2) % 3] = centre(rest % CUBE_MAP);
    d
}

/// The fewest triangles a piece of [`mesh_pieces`] is made of (fewer pieces per link are not
/// worth their boxes).
pub const MIN_PIECE_TRIANGLES: usize = 32;

/// A lower bound of the distance of two links from their convex pieces (placed at `pa`, `pb`),
/// if below `tau`, else `tau`; 0 when two pieces touch. The distance itself where both links are
/// [`LinkPieces::solid`]. With the pair of pieces found closest (a seed for the next query: it is
/// measured first, so the traversal of the two trees prunes by its distance from the start).
fn pieces_distance_below(
    pa: &Isometry3<f64>,
    a: &LinkPieces,
    pb: &Isometry3<f64>,
    b: &LinkPieces,
    tau: f64,
    seed: Option<(u32, u32)>,
) -> (f64, Option<(u32, u32)>) {
    // Link a's frame in link b's (for a's boxes), and b's in a's (for GJK).
    let ab = pb.inv_mul(pa);
    let ba = pa.inv_mul(pb);
    // Two pieces' distance if below `limit`, else a value of at least `limit`.
    let piece_distance_below =
        |i: usize, j: usize, limit: f64| piece_distance(&ba, &a.list[i], &b.list[j], limit);
    let best = std::cell::Cell::new(tau);
    let mut closest = None;
    if let Some((i, j)) =
        seed.filter(|&(i, j)| (i as usize) < a.list.len() && (j as usize) < b.list.len())
    {
        let d = piece_distance_below(i as usize, j as usize, tau);
        if d < best.get() {
            best.set(d);
            closest = seed;
        }
    }
    if best.get() <= 0.0 {
        return (0.0, closest);
    }
    // A large piece against a group of the other link's pieces: the piece's hull against the
    // group's box, tighter than two boxes (a forearm's box holds much of the palm's).
    // (Up to `limit`, like the pieces.)
    let hull_box =
        |p: &Piece, bx: &parry3d_f64::bounding_volume::Aabb, to_p: &Isometry3<f64>, limit: f64| {
            let cuboid = parry3d_f64::shape::Cuboid::new(bx.half_extents());
            let at = to_p * Isometry3::translation(bx.center().x, bx.center().y, bx.center().z);
            let dir = p.aabb.center() - at.translation.vector;
            gjk_distance_below(&at, p, &cuboid, dir.coords, limit + p.slack) - p.slack
        };
    let pairs = a.bvh.leaf_pairs(&b.bvh, |na, nb| {
        let limit = best.get();
        if aabb_distance(&na.aabb().transform_by(&ab), &nb.aabb()) >= limit {
            return false;
        }
        match (na.leaf_data(), nb.leaf_data()) {
            (Some(i), None) if a.list[i as usize].large() => {
                hull_box(&a.list[i as usize], &nb.aabb(), &ba, limit) < limit
            }
            (None, Some(j)) if b.list[j as usize].large() => {
                hull_box(&b.list[j as usize], &na.aabb(), &ab, limit) < limit
            }
            _ => true,
        }
    });
    for (i, j) in pairs {
        let (i, j) = (i as usize, j as usize);
        // The traversal does not test the roots' children: leaves are tested here again.
        if aabb_distance(&a.list[i].aabb.transform_by(&ab), &b.list[j].aabb) >= best.get() {
            continue;
        }
        let d = piece_distance_below(i, j, best.get());
        if d < best.get() {
            best.set(d);
            closest = Some((i as u32, j as u32));
            if d <= 0.0 {
                return (0.0, closest);
            }
        }
    }
    (best.get(), closest)
}

/// The distance of pieces `p` and `q` (`q` placed at `pq` in `p`'s frame) if it is below
/// `limit`, else a value of at least `limit`: GJK started along the line between the hulls' box
/// centres, stopped as soon as a direction separates them by more than `limit`.
fn gjk_distance_below<P: SupportMap, Q: SupportMap>(
    pq: &Isometry3<f64>,
    p: &P,
    q: &Q,
    dir: nalgebra::Vector3<f64>,
    limit: f64,
) -> f64 {
    use parry3d_f64::query::gjk::{self, CSOPoint, GJKResult, VoronoiSimplex};
    let dir = nalgebra::Unit::try_new(dir, 1e-12).unwrap_or(nalgebra::Vector3::x_axis());
    let mut simplex = VoronoiSimplex::new();
    simplex.reset(CSOPoint::from_shapes(pq, p, q, &dir));
    match gjk::closest_points(pq, p, q, limit, true, &mut simplex) {
        GJKResult::Intersection => 0.0,
        GJKResult::ClosestPoints(a, b, _) => nalgebra::distance(&a, &b),
        GJKResult::NoIntersection(dir) => {
            // Also what GJK returns when it does not converge: the separation along `dir` is
            // checked again (a lower bound of the distance along any direction), and the
            // full distance taken where it does not prove `limit`.
            let sep = -dir.dot(&CSOPoint::from_shapes(pq, p, q, &dir).point.coords);
            if sep > limit {
                sep
            } else {
                query::details::distance_support_map_support_map(pq, p, q)
            }
        }
        GJKResult::Proximity(_) => query::details::distance_support_map_support_map(pq, p, q),
    }
}

/// Pieces `p` and `q`'s distance (`q` placed at `pq` in `p`'s frame) if below `limit`, else a
/// value of at least `limit`; 0 where they touch. Their slack is taken off.
fn piece_distance(pq: &Isometry3<f64>, p: &Piece, q: &Piece, limit: f64) -> f64 {
    let dir = p.aabb.center() - pq * q.aabb.center();
    (gjk_distance_below(pq, p, q, dir, limit + p.slack + q.slack) - p.slack - q.slack).max(0.0)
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

    /// A lower bound of the distance of links `a` and `b`'s exact shapes if below `tau`, else
    /// `tau` (0 when they intersect): their convex pieces' distance where the pieces are apart
    /// or both links are solid pieces, else [`Robot::links_distance_below`].
    pub fn links_distance_lower_bound(&self, st: &KinState, a: LinkId, b: LinkId, tau: f64) -> f64 {
        self.measure_pair(st, a, b, tau, tau, None).0
    }

    /// The measure behind [`Robot::links_distance_lower_bound`]: the pieces up to `tau`, the
    /// triangles (up to `tau_triangles`) only where pieces that are not the links' shape touch;
    /// with the closest pair of pieces (`seed`: the one to measure first).
    fn measure_pair(
        &self,
        st: &KinState,
        a: LinkId,
        b: LinkId,
        tau: f64,
        tau_triangles: f64,
        seed: Option<(u32, u32)>,
    ) -> (f64, Option<(u32, u32)>) {
        let (ga, gb) = (&self.geom.pieces[a], &self.geom.pieces[b]);
        if !ga.is_empty() && !gb.is_empty() {
            let (d, closest) = pieces_distance_below(&st.poses[a], ga, &st.poses[b], gb, tau, seed);
            if d > 0.0 || (ga.solid && gb.solid) {
                return (d, closest);
            }
        }
        (self.links_distance_below(st, a, b, tau_triangles), None)
    }

    /// Bound on how much the distance between links `a` and `b` (checked pair `p`) can change
    /// between configurations `q0` and `q` (m): the joints both chains share move them rigidly
    /// together and are left out.
    pub(crate) fn pair_motion_bound(
        &self,
        p: usize,
        a: LinkId,
        b: LinkId,
        q0: &[f64],
        q: &[f64],
    ) -> f64 {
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
            .map(|j| j.motion(q0, q, true))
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

    /// How far apart the per-pair memory proves checked pair `p` (links `a`, `b`) at
    /// configuration `q` (not apart where not positive): a pair at least `d` apart at `q0` is at
    /// least `d - b` apart at `q`, where `b` is the [`Robot::pair_motion_bound`] from `q0` to `q`
    /// (a point's position depends on the configuration only, so the straight-line bound holds
    /// whatever the path).
    fn remembered_margin(
        &self,
        p: usize,
        a: LinkId,
        b: LinkId,
        q: &[f64],
        memory: &PairMemory,
    ) -> f64 {
        let d = memory.apart[p];
        if d <= 0.0 {
            return d;
        }
        d - self.pair_motion_bound(p, a, b, &memory.at[p * memory.dof..(p + 1) * memory.dof], q)
    }

    /// A lower bound of the exact shapes' distance of checked pair `pd` at configuration `q`, 0
    /// exactly when they intersect, remembered for the pair: its convex pieces first (cheap, up
    /// to [`PIECES_REACH`]; the pieces found closest last time first), its triangles only where
    /// pieces touch (up to [`MEMORY_DISTANCE`]) and are not the links' shape
    /// ([`LinkPieces::solid`]).
    fn measure_remembered(
        &self,
        st: &KinState,
        q: &[f64],
        pd: &PairDistance,
        memory: &mut PairMemory,
    ) -> f64 {
        let seed = memory.closest[pd.pair];
        let (d, closest) = self.measure_pair(st, pd.a, pd.b, PIECES_REACH, MEMORY_DISTANCE, seed);
        memory.closest[pd.pair] = closest.or(seed);
        if d > 0.0 {
            memory.remember(pd.pair, d, q);
        } else {
            memory.forget(pd.pair);
        }
        d
    }

    /// The pairs of convex pieces of links `a` and `b` (after [`Robot::fk`]) closer than
    /// `limit`, each with its distance (0 where they touch), nearest first: the only piece pairs that can come
    /// within `limit - b` of each other while the links move relative to each other by at most
    /// `b` (the list [`Robot::potential_distance`] keeps between its queries). Empty where either
    /// link has no pieces.
    pub(crate) fn piece_pairs_within(
        &self,
        st: &KinState,
        a: LinkId,
        b: LinkId,
        limit: f64,
        out: &mut Vec<(u32, u32, f64)>,
    ) {
        out.clear();
        let (ga, gb) = (&self.geom.pieces[a], &self.geom.pieces[b]);
        if ga.is_empty() || gb.is_empty() {
            return;
        }
        let (pa, pb) = (&st.poses[a], &st.poses[b]);
        let ab = pb.inv_mul(pa);
        let ba = pa.inv_mul(pb);
        let pairs = ga.bvh.leaf_pairs(&gb.bvh, |na, nb| {
            aabb_distance(&na.aabb().transform_by(&ab), &nb.aabb()) < limit
        });
        for (i, j) in pairs {
            let (p, q) = (&ga.list[i as usize], &gb.list[j as usize]);
            if aabb_distance(&p.aabb.transform_by(&ab), &q.aabb) >= limit {
                continue;
            }
            let d = piece_distance(&ba, p, q, limit);
            if d < limit {
                out.push((i, j, d));
            }
        }
        out.sort_by(|x, y| x.2.total_cmp(&y.2));
    }

    /// Links `a` and `b`'s distance over the piece pairs `pairs` (after [`Robot::fk`]; as
    /// [`Robot::piece_pairs_within`] gave them, by distance, at a configuration from which the
    /// links have since moved relative to each other by at most `moved`), with
    /// the witness points and normal of the closest two: a lower bound of the meshes' distance
    /// (the pieces enclose the meshes' surfaces) that the fitted proxies, which enclose the
    /// whole mesh, can underestimate by centimetres (YuMi's torso against the shoulder link:
    /// proxies within 1 cm, meshes 5 cm apart). `None` where no pair is closer than `limit`;
    /// a distance of at most 0 without witnesses where two pieces touch.
    pub(crate) fn piece_pairs_distance(
        &self,
        st: &KinState,
        pd: &PairDistance,
        pairs: &[(u32, u32, f64)],
        moved: f64,
        limit: f64,
    ) -> Option<PairDistance> {
        use parry3d_f64::query::gjk::{self, CSOPoint, GJKResult, VoronoiSimplex};
        let (ga, gb) = (&self.geom.pieces[pd.a], &self.geom.pieces[pd.b]);
        let (pa, pb) = (&st.poses[pd.a], &st.poses[pd.b]);
        let ba = pa.inv_mul(pb);
        // Where pieces touch: the proxies' result, at most 0 (a direction out).
        let touching = || PairDistance {
            distance: pd.distance.min(0.0),
            ..pd.clone()
        };
        let mut best = (limit, None);
        for &(i, j, then) in pairs {
            if then - moved >= best.0 {
                // This pair and every later one (farther then) cannot be closer now.
                break;
            }
            let (p, q) = (&ga.list[i as usize], &gb.list[j as usize]);
            let d = piece_distance(&ba, p, q, best.0);
            if d <= 0.0 {
                return Some(touching());
            }
            if d < best.0 {
                best = (d, Some((i, j)));
            }
        }
        let (i, j) = best.1?;
        let (p, q) = (&ga.list[i as usize], &gb.list[j as usize]);
        let dir = p.aabb.center() - ba * q.aabb.center();
        let dir = nalgebra::Unit::try_new(dir, 1e-12).unwrap_or(nalgebra::Vector3::x_axis());
        let mut simplex = VoronoiSimplex::new();
        simplex.reset(CSOPoint::from_shapes(&ba, p, q, &dir));
        match gjk::closest_points(&ba, p, q, f64::MAX, true, &mut simplex) {
            GJKResult::ClosestPoints(x, y, _) => {
                let (wa, wb) = (pa * x, pa * y);
                let gap = wb - wa;
                let len = gap.norm();
                if len <= 1e-12 {
                    return Some(touching());
                }
                Some(PairDistance {
                    pair: pd.pair,
                    a: pd.a,
                    b: pd.b,
                    distance: len - p.slack - q.slack,
                    point_a: wa.coords,
                    point_b: wb.coords,
                    normal: gap / len,
                })
            }
            _ => Some(touching()),
        }
    }

    /// Whether either link's proxies are fitted to meshes (so its exact shape is the mesh).
    pub(crate) fn pair_fitted(&self, a: LinkId, b: LinkId) -> bool {
        self.geom.fitted[a] || self.geom.fitted[b]
    }

    /// Clearance of one pair whose proxies are closer than the clearance so far (a lower bound
    /// of its exact shapes' distance, 0 when they intersect): the proxies' distance where the
    /// proxies are the exact shapes; else the larger of the proxies' distance and the pair's
    /// measure ([`Robot::measure_remembered`]).
    fn clearance(
        &self,
        st: &KinState,
        q: &[f64],
        pd: &PairDistance,
        memory: &mut PairMemory,
    ) -> f64 {
        if !self.pair_fitted(pd.a, pd.b) {
            if pd.distance > 0.0 {
                memory.remember(pd.pair, pd.distance, q);
            } else {
                memory.forget(pd.pair);
            }
            return pd.distance;
        }
        pd.distance.max(self.measure_remembered(st, q, pd, memory))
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
        self.check_path_until(positions, max_step, &mut || false)
            .expect("never stopped")
    }

    /// [`Robot::check_path`], asking `stop` before every segment and every configuration within
    /// one: `None` when it said stop (at 5000 path points the whole check took 7-19 s, a
    /// segment a few milliseconds).
    pub fn check_path_until(
        &self,
        positions: &[f64],
        max_step: f64,
        stop: &mut dyn FnMut() -> bool,
    ) -> Option<PathCheck> {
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
        let mut memory = PairMemory::new(self.geom.pairs.len(), dof);
        // The pairs that can come closer than the clearance so far within the segment.
        let mut near = Vec::new();
        let mut bounds = Vec::new();
        // Whether the segment's first configuration is the previous one's last (checked), and
        // whether `st` holds the configuration last checked (the kinematics are computed only
        // where a pair is not proven apart by the memory).
        let (mut at_start, mut current) = (false, false);
        let segments = n.saturating_sub(1).max(usize::from(n == 1));
        for k in 0..segments {
            if stop() {
                return None;
            }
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
                at_start = false;
                continue;
            }
            let bound = self.segment_motion_bound(qa, qb);
            let steps =
                ((bound / max_step).ceil() as usize).clamp(1, MAX_CONFIGURATIONS_PER_SEGMENT);
            res.max_link_step = res.max_link_step.max(bound / steps as f64);
            // The segment's first configuration is the previous segment's last: checked once.
            let first = if at_start { 1 } else { 0 };
            if !(at_start && current) {
                self.fk(qa, &mut st);
            }
            // A pair whose proxies are farther apart at the start than its links can move
            // towards each other over the whole segment, plus the clearance so far, neither
            // touches nor lowers the clearance in it.
            let cutoff = res.min_distance.max(1e-9);
            self.distances(&st, f64::INFINITY, &mut pds);
            // Per near pair, its motion bound over the segment and the segment parameter up to
            // which the memory proves it apart (the memory's distance less the bound from its
            // configuration to `qa`, then this segment's bound, which grows linearly along it:
            // the bound is a weighted sum of the joints' motions).
            self.motion_bounds(qa, qb, true, &mut bounds);
            near.clear();
            near.extend(pds.iter().filter_map(|pd| {
                let b = self.pair_bound_in(&bounds, pd.pair, pd.a, pd.b);
                (pd.distance - b < cutoff).then(|| {
                    let apart = self.remembered_margin(pd.pair, pd.a, pd.b, qa, &memory);
                    (pd.pair, b, apart / b)
                })
            }));
            current = true;
            let mut hit = false;
            for i in first..=steps {
                // A long segment (up to MAX_CONFIGURATIONS_PER_SEGMENT) asks again on its way.
                if i > first && stop() {
                    return None;
                }
                let s = i as f64 / steps as f64;
                if i > 0 {
                    for j in 0..dof {
                        q[j] = qa[j] + s * (qb[j] - qa[j]);
                    }
                    current = false;
                } else {
                    q.copy_from_slice(qa);
                }
                res.configurations += 1;
                for (p, seg_bound, until) in near.iter_mut() {
                    let p = *p;
                    if s < *until {
                        continue;
                    }
                    let (a, b) = self.geom.pairs[p];
                    let apart = self.remembered_margin(p, a, b, &q, &memory);
                    if apart > 0.0 {
                        *until = s + apart / *seg_bound;
                        continue;
                    }
                    if !current {
                        self.fk(&q, &mut st);
                        current = true;
                    }
                    // Pairs closer than the clearance so far matter (and every overlapping one);
                    // the others are remembered apart by their proxies' distance.
                    let cutoff = res.min_distance.max(1e-9);
                    let reach = cutoff.max(PROXIES_REACH);
                    self.distances_of(&st, std::iter::once(p), reach, &mut pds);
                    let Some(pd) = pds.first() else {
                        memory.remember(p, reach, &q);
                        *until = s + reach / *seg_bound;
                        continue;
                    };
                    if pd.distance >= cutoff {
                        memory.remember(p, pd.distance, &q);
                        *until = s + pd.distance / *seg_bound;
                        continue;
                    }
                    let c = self.clearance(&st, &q, pd, &mut memory);
                    *until = s + memory.apart[p] / *seg_bound;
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
            at_start = !hit && n > 1;
            if hit {
                res.colliding_segments += 1;
            }
        }
        Some(res)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::XorShift;

    /// Guards the pieces' enclosure: every triangle of every built-in link mesh lies in one of
    /// the link's convex pieces (a triangle outside would be a part of the link the verdict's
    /// first test does not see).
    #[test]
    fn every_links_pieces_enclose_its_mesh() {
        // Corners suffice: the points within a distance of a convex piece form a convex set, so a
        // triangle whose corners are within a piece's slack of it lies within that slack of it.
        let robot = Robot::builtin("yumi-inspire").unwrap();
        let (mut with_pieces, mut worst) = (0, 0.0f64);
        for l in 0..robot.link_names().len() {
            let (Some(m), pieces) = (robot.link_mesh(l), &robot.geom.pieces[l]) else {
                continue;
            };
            if pieces.is_empty() {
                continue;
            }
            with_pieces += 1;
            for t in &m.triangles {
                let corners = t.map(|i| m.vertices[i as usize]);
                let within = |p: &Piece| {
                    let near = p.aabb.loosened(p.slack + 1e-12);
                    corners.iter().all(|c| near.contains_local_point(c))
                        && corners.iter().all(|c| p.distance_to_point(c) <= p.slack)
                };
                assert!(
                    pieces.list.iter().any(within),
                    "{}: a triangle outside every piece",
                    robot.link_names()[l]
                );
            }
            worst = pieces.list.iter().map(|p| p.slack).fold(worst, f64::max);
        }
        eprintln!("{with_pieces} links with pieces; largest slack {worst:e} m");
        assert!(worst < 1e-3, "a piece's slack is {worst} m");
        assert!(with_pieces >= 30, "only {with_pieces} links have pieces");
    }

    /// Guards the motion bound the path check's spacing and memory rest on: between two
    /// configurations, no vertex of any link's mesh moves farther than
    /// [`Robot::link_motion_bound`] says (its terms use each revolute joint's distance from its
    /// axis, not from its origin).
    #[test]
    fn no_mesh_vertex_or_piece_corner_moves_farther_than_the_motion_bound() {
        let robot = Robot::builtin("yumi-inspire").unwrap();
        let mut rng = XorShift(5);
        let (mut s0, mut s1) = (robot.new_state(), robot.new_state());
        let mut tightest = f64::INFINITY;
        for trial in 0..40 {
            // Small steps and large ones; every fourth moves one joint only.
            let size = [0.01, 0.1, 0.5, 2.0][trial % 4];
            let only = rng.uniform() < 0.25;
            let (q0, q1) = crate::robot::random_move(&robot, &mut rng, size, only);
            robot.fk(&q0, &mut s0);
            robot.fk(&q1, &mut s1);
            for l in 0..robot.link_names().len() {
                let Some(m) = robot.link_mesh(l) else {
                    continue;
                };
                // The verdict measures the convex pieces: their corners must be bound too.
                let corners = robot.geom.pieces[l].corners().map(|(c, _)| c);
                let moved = m
                    .vertices
                    .iter()
                    .copied()
                    .chain(corners)
                    .map(|v| (s1.poses[l] * v - s0.poses[l] * v).norm())
                    .fold(0.0, f64::max);
                let bound = robot.link_motion_bound(l, 0, &q0, &q1);
                assert!(
                    moved <= bound + 1e-12,
                    "{}: a vertex moved {moved} m, the bound is {bound} m",
                    robot.link_names()[l]
                );
                if moved > 1e-4 {
                    tightest = tightest.min(bound / moved);
                }
            }
        }
        eprintln!("bound / motion at least {tightest:.3}");
    }

    /// Guards the pieces' support map: the corner it gives is the one a scan of all corners
    /// finds farthest, for every piece of the built-in robot (the climb along the hull's edges of
    /// YuMi's parts of thousands of corners, the scan of the hands' small cell hulls) and
    /// directions all around.
    #[test]
    fn climbing_finds_the_farthest_corner() {
        let robot = Robot::builtin("yumi-inspire").unwrap();
        let mut rng = XorShift(11);
        let mut checked = 0;
        for l in 0..robot.link_names().len() {
            for p in &robot.geom.pieces[l].list {
                for _ in 0..20 {
                    let d = nalgebra::Vector3::new(
                        rng.uniform() - 0.5,
                        rng.uniform() - 0.5,
                        rng.uniform() - 0.5,
                    );
                    assert_eq!(
                        cube_map_cell(&cube_map_direction(cube_map_cell(&d))),
                        cube_map_cell(&d)
                    );
                    let climbed = p.local_support_point(&d).coords.dot(&d);
                    let scanned = p
                        .points
                        .iter()
                        .map(|c| c.coords.dot(&d))
                        .fold(f64::NEG_INFINITY, f64::max);
                    assert!(
                        climbed >= scanned - 1e-12,
                        "{}: climbed to {climbed}, the farthest corner is at {scanned}",
                        robot.link_names()[l]
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 1000, "{checked} directions checked");
    }

    /// Guards the path check's memory and its per-segment skipping: on paths wandering from
    /// home (into collisions, and with the fingers moving), it reports colliding exactly the
    /// segments, and first at exactly the configuration, that a check of every checked pair at
    /// every one of its configurations does.
    #[test]
    fn the_memory_hides_no_collision() {
        let robot = Robot::builtin("yumi-inspire").unwrap();
        let mut rng = XorShift(13);
        let dof = robot.dof();
        let mut st = robot.new_state();
        let mut pds = Vec::new();
        let (mut colliding, mut free) = (0, 0);
        for k in 0..10 {
            let mut path = Vec::new();
            let mut q = robot.home();
            for _ in 0..5 {
                for (j, x) in q.iter_mut().enumerate() {
                    let step = if j < 14 || k % 2 == 1 { 0.5 } else { 0.0 };
                    *x = (*x + step * (rng.uniform() - 0.5))
                        .clamp(robot.lower()[j], robot.upper()[j]);
                }
                path.extend_from_slice(&q);
            }
            let check = robot.check_path(&path, DEFAULT_MAX_STEP);
            // Every configuration of every segment, every pair whose proxies overlap.
            let mut segments = Vec::new();
            for seg in 0..4 {
                let (qa, qb) = (&path[seg * dof..][..dof], &path[(seg + 1) * dof..][..dof]);
                let bound = robot.segment_motion_bound(qa, qb);
                let steps = ((bound / DEFAULT_MAX_STEP).ceil() as usize)
                    .clamp(1, MAX_CONFIGURATIONS_PER_SEGMENT);
                let first_hit = (0..=steps).find(|&i| {
                    let s = i as f64 / steps as f64;
                    let qc: Vec<f64> = qa.iter().zip(qb).map(|(x, y)| x + s * (y - x)).collect();
                    robot.fk(&qc, &mut st);
                    robot.distances(&st, 1e-9, &mut pds);
                    pds.iter().any(|pd| {
                        pd.distance < 0.0
                            && (!robot.pair_fitted(pd.a, pd.b)
                                || robot.links_distance_lower_bound(&st, pd.a, pd.b, 1e-9) <= 0.0)
                    })
                });
                if let Some(i) = first_hit {
                    segments.push((seg, i as f64 / steps as f64));
                }
            }
            assert_eq!(
                check.colliding_segments,
                segments.len(),
                "path {k}: {segments:?}"
            );
            let first = check.first_collision.as_ref().map(|c| (c.segment, c.at));
            assert_eq!(first, segments.first().copied(), "path {k}");
            if segments.is_empty() {
                free += 1;
            } else {
                colliding += 1;
            }
        }
        // Both kinds of path were tried.
        assert!(
            colliding >= 2 && free >= 2,
            "{colliding} colliding, {free} free"
        );
    }

    /// Guards the verdict's first test: with the pieces a path collides wherever, and no later
    /// than, it does on the triangles alone; where the pieces (solid where they are the links'
    /// shape) find a collision first, one link's mesh is inside the other's pieces there, or
    /// within the pieces' slack of touching: a link inside another, which surfaces alone miss.
    #[test]
    fn pieces_see_every_collision_the_triangles_see() {
        let robot = Robot::builtin("yumi-inspire").unwrap();
        let mut bare = robot.clone();
        bare.geom.pieces = vec![LinkPieces::default(); robot.link_names().len()];
        let mut rng = XorShift(7);
        let home = robot.home();
        let (mut colliding, mut free, mut earlier) = (0, 0, 0);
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
            assert!(a.colliding_segments >= b.colliding_segments);
            let at = |c: &Option<PathCollision>| c.as_ref().map(|c| c.segment as f64 + c.at);
            if let Some(tb) = at(&b.first_collision) {
                assert!(at(&a.first_collision).is_some_and(|ta| ta <= tb + 1e-12));
            }
            if at(&a.first_collision) != at(&b.first_collision) {
                earlier += 1;
                let c = a.first_collision.clone().unwrap();
                let dof = robot.dof();
                let (qa, qb) = (
                    &path[c.segment * dof..][..dof],
                    &path[(c.segment + 1) * dof..][..dof],
                );
                let qc: Vec<f64> = qa.iter().zip(qb).map(|(x, y)| x + c.at * (y - x)).collect();
                let mut st = robot.new_state();
                robot.fk(&qc, &mut st);
                let (l1, l2) = c.pair;
                let inside = |x: usize, y: usize| {
                    let (Some(m), pieces) = (robot.link_mesh(x), &robot.geom.pieces[y]) else {
                        return false;
                    };
                    let to_y = st.poses[y].inv_mul(&st.poses[x]);
                    m.vertices.iter().any(|v| {
                        let p = to_y * v;
                        pieces.list.iter().any(|pc| pc.distance_to_point(&p) <= 0.0)
                    })
                };
                let slack = |l: usize| {
                    robot.geom.pieces[l]
                        .list
                        .iter()
                        .map(|p| p.slack)
                        .fold(0.0, f64::max)
                };
                let touching =
                    robot.links_distance_below(&st, l1, l2, 1.0) <= slack(l1) + slack(l2);
                assert!(
                    inside(l1, l2) || inside(l2, l1) || touching,
                    "{} and {}: the pieces collide, the meshes are apart and not inside each other",
                    robot.link_names()[l1],
                    robot.link_names()[l2]
                );
            }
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
        eprintln!("{colliding} colliding paths, {earlier} found earlier by the pieces");
    }
}
