//! Proxies for the optimiser: a few primitives fitted automatically to a link's collision mesh,
//! enclosing every triangle of it, as tight as this simple search finds.
//!
//! The mesh's triangles are cut into k pieces by clustering their centroids (k-means, so every
//! triangle belongs to one piece); each piece gets the smallest capsule this search finds
//! that encloses all vertices of its triangles (a capsule is convex, so it then encloses the
//! triangles themselves, and the union of the pieces' capsules encloses the whole mesh). A
//! capsule for a point set: for each candidate axis direction (the principal axes of the piece's
//! hull, and the link frame's axes), the axis passes through the centre of the smallest circle
//! enclosing the points projected across it (Welzl), and the radius is chosen (a 1-D search) to
//! minimise the capsule's volume, the axis endpoints following from the radius. A box can
//! replace a capsule where it is much smaller ([`BOX_PREFERENCE`], off by default). k grows from 1 to
//! [`MAX_PIECES`] while each step saves at least [`PIECE_GAIN`] of the volume.
//!
//! Deterministic: the same mesh gives the same proxies.

use super::mesh::LinkMesh;
use super::urdf::Primitive;
use nalgebra::{
    Isometry3, Matrix3, Point3, Rotation3, SymmetricEigen, Translation3, UnitQuaternion, Vector2,
    Vector3,
};

/// Most primitives per link.
pub const MAX_PIECES: usize = 4;
/// Most closed bodies of a mesh that get one primitive each (see [`fit_proxies`]).
pub const MAX_RUN_PIECES: usize = 8;
/// A further piece is taken only when it lowers the proxies' volume by at least this fraction.
pub const PIECE_GAIN: f64 = 0.15;
/// A box replaces a piece's capsule when its volume is below this fraction of the capsule's. 0:
/// capsules only. Boxes fit the hands' flat links more tightly (fingers x0.85 of the capsule's
/// volume), but two boxes have no closed-form distance (parry, slower) and a run with box fingers
/// left the two hands touching in the mirrored circle where capsules did not, so they are off.
pub const BOX_PREFERENCE: f64 = 0.0;
/// The same for the primitive of one closed body of a mesh of several ([`MAX_RUN_PIECES`]): YuMi's
/// torso plates, which a capsule fits badly (its boxes are x0.24 to x0.52 of the capsules). Only
/// the torso is such a mesh among the built-in links, so no two boxes are ever a checked pair.
pub const BODY_BOX_PREFERENCE: f64 = 0.6;
/// Added to every fitted radius and half extent (m): the meshes' f32 coordinates and rounding.
pub const FIT_SLACK: f64 = 1e-6;

/// What was fitted to one link.
#[derive(Debug, Clone)]
pub struct Fit {
    pub primitives: Vec<Primitive>,
    /// Sum of the primitives' volumes (m^3; an upper bound of their union's).
    pub proxy_volume: f64,
    /// Volume of the convex hull of the mesh (m^3).
    pub hull_volume: f64,
}

/// Volume of a primitive.
pub fn primitive_volume(p: &Primitive) -> f64 {
    use std::f64::consts::PI;
    match p {
        Primitive::Capsule { a, b, radius } => {
            PI * radius * radius * (b - a).norm() + 4.0 / 3.0 * PI * radius.powi(3)
        }
        Primitive::Cuboid { half, .. } => 8.0 * half.x * half.y * half.z,
        Primitive::Cylinder {
            half_height,
            radius,
            ..
        } => 2.0 * PI * radius * radius * half_height,
    }
}

/// Fit proxies to a mesh (link frame). `None` for a mesh without triangles.
pub fn fit_proxies(mesh: &LinkMesh) -> Option<Fit> {
    if mesh.triangles.is_empty() {
        return None;
    }
    let all: Vec<Point3<f64>> = used_vertices(mesh, &(0..mesh.triangles.len()).collect::<Vec<_>>());
    let (hull, hull_volume) = match parry3d_f64::transformation::try_convex_hull(&all) {
        Ok((vertices, triangles)) if vertices.len() >= 4 => {
            let v = LinkMesh {
                vertices,
                triangles,
            };
            let vol = v.volume();
            (v.vertices, vol)
        }
        _ => (all.clone(), 0.0),
    };
    // Triangle centroids, clustered (k-means) for k pieces.
    let cents: Vec<Vector3<f64>> = mesh
        .triangles
        .iter()
        .map(|t| {
            t.iter().fold(Vector3::zeros(), |acc, &v| {
                acc + mesh.vertices[v as usize].coords
            }) / 3.0
        })
        .collect();
    let mut best: Option<(Vec<Primitive>, f64)> = None;
    for k in 1..=MAX_PIECES.min(mesh.triangles.len()) {
        let mut prims = Vec::with_capacity(k);
        if k == 1 {
            prims.push(fit_piece(&hull, BOX_PREFERENCE));
        } else {
            for tris in kmeans(&cents, k) {
                if !tris.is_empty() {
                    prims.push(fit_piece(
                        &hull_points(&used_vertices(mesh, &tris)),
                        BOX_PREFERENCE,
                    ));
                }
            }
        }
        let vol: f64 = prims.iter().map(primitive_volume).sum();
        match &best {
            Some((_, v)) if vol > (1.0 - PIECE_GAIN) * v => break,
            _ => best = Some((prims, vol)),
        }
    }
    // A mesh of a few closed bodies (YuMi's torso is six): one primitive per body, where that
    // saves PIECE_GAIN of the volume like a further piece must (a body's flat plate gets a box).
    if let Some(runs) = mesh
        .closed_runs()
        .filter(|r| (2..=MAX_RUN_PIECES).contains(&r.len()))
    {
        let prims: Vec<Primitive> = runs
            .into_iter()
            .map(|r| {
                let pts = hull_points(&used_vertices(mesh, &r.collect::<Vec<_>>()));
                fit_piece(&pts, BODY_BOX_PREFERENCE)
            })
            .collect();
        let vol: f64 = prims.iter().map(primitive_volume).sum();
        if best
            .as_ref()
            .is_none_or(|(_, v)| vol <= (1.0 - PIECE_GAIN) * v)
        {
            best = Some((prims, vol));
        }
    }
    let (primitives, proxy_volume) = best?;
    Some(Fit {
        primitives,
        proxy_volume,
        hull_volume,
    })
}

/// A tight conservative stand-in for a mesh's surface: the mesh's triangles clipped to the cells
/// of a grid of edge `cell` (m), and the convex hull of the clipped pieces within each cell (a
/// patch whose points are all but coplanar is thickened by [`FLAT_PATCH_OFFSET`] on both sides).
/// Every point of every triangle lies in the hull of its cell, so the union of the cells' hulls
/// encloses the surface; each hull deviates from it by at most the cell's size.
pub fn surface_cells(mesh: &LinkMesh, cell: f64) -> LinkMesh {
    use std::collections::BTreeMap;
    let mut cells: BTreeMap<[i64; 3], Vec<Point3<f64>>> = BTreeMap::new();
    for t in &mesh.triangles {
        let tri = t.map(|i| mesh.vertices[i as usize]);
        let lo = tri
            .iter()
            .fold(Vector3::repeat(f64::INFINITY), |a, p| a.inf(&p.coords));
        let hi = tri
            .iter()
            .fold(Vector3::repeat(f64::NEG_INFINITY), |a, p| a.sup(&p.coords));
        let (c0, c1) = (
            lo.map(|x| (x / cell).floor() as i64),
            hi.map(|x| (x / cell).floor() as i64),
        );
        for i in c0.x..=c1.x {
            for j in c0.y..=c1.y {
                for k in c0.z..=c1.z {
                    let key = [i, j, k];
                    let bmin = Vector3::new(i as f64, j as f64, k as f64) * cell;
                    let poly = clip_to_box(&tri, &bmin, &(bmin + Vector3::repeat(cell)));
                    if !poly.is_empty() {
                        cells.entry(key).or_default().extend(poly);
                    }
                }
            }
        }
    }
    // Each cell's points (a flat patch thickened), then neighbouring cells merged greedily while
    // the merged hull is barely larger than the two (flat faces become slabs).
    let mut pieces: Vec<(Vec<Point3<f64>>, f64)> = Vec::with_capacity(cells.len());
    let mut slot: BTreeMap<[i64; 3], usize> = BTreeMap::new();
    for (key, pts) in &cells {
        let pts = thicken(pts);
        let v = hull_volume(&pts);
        slot.insert(*key, pieces.len());
        pieces.push((pts, v));
    }
    let mut owner: Vec<usize> = (0..pieces.len()).collect();
    fn find(owner: &mut [usize], mut i: usize) -> usize {
        while owner[i] != i {
            owner[i] = owner[owner[i]];
            i = owner[i];
        }
        i
    }
    for (key, &i) in &slot {
        for d in [[1, 0, 0], [0, 1, 0], [0, 0, 1]] {
            let nk = [key[0] + d[0], key[1] + d[1], key[2] + d[2]];
            let Some(&j) = slot.get(&nk) else { continue };
            let (a, b) = (find(&mut owner, i), find(&mut owner, j));
            if a == b {
                continue;
            }
            let mut merged = pieces[a].0.clone();
            merged.extend_from_slice(&pieces[b].0);
            let merged = hull_points(&merged);
            let v = hull_volume(&merged);
            if v <= MERGE_GROWTH * (pieces[a].1 + pieces[b].1) + MERGE_SLACK * cell.powi(3) {
                pieces[a] = (merged, v);
                pieces[b].0.clear();
                owner[b] = a;
            }
        }
    }
    let mut out = LinkMesh::default();
    for (i, (pts, _)) in pieces.iter().enumerate() {
        if owner[i] != i || pts.is_empty() {
            continue;
        }
        if let Ok((vertices, triangles)) = parry3d_f64::transformation::try_convex_hull(pts) {
            if vertices.len() >= 4 {
                out.append(&LinkMesh {
                    vertices,
                    triangles,
                });
            }
        }
    }
    out
}

/// A merge of two pieces of [`surface_cells`] is taken when the merged hull's volume is at most
/// this factor times the two volumes, plus [`MERGE_SLACK`] cells.
pub const MERGE_GROWTH: f64 = 1.05;
pub const MERGE_SLACK: f64 = 0.02;

/// The points of a patch, thickened by [`FLAT_PATCH_OFFSET`] along its normal when all but flat.
pub(crate) fn thicken(pts: &[Point3<f64>]) -> Vec<Point3<f64>> {
    let (axes, c) = principal_axes(pts);
    let n = axes.column(2).into_owned();
    let spread = pts
        .iter()
        .map(|p| (p.coords - c).dot(&n).abs())
        .fold(0.0, f64::max);
    if spread >= FLAT_PATCH_OFFSET {
        return pts.to_vec();
    }
    pts.iter()
        .flat_map(|p| [p + n * FLAT_PATCH_OFFSET, p - n * FLAT_PATCH_OFFSET])
        .collect()
}

/// How far a flat patch of [`surface_cells`] is thickened on each side (m).
pub const FLAT_PATCH_OFFSET: f64 = 5e-5;

/// The part of triangle `tri` inside the box [`lo`, `hi`] (Sutherland-Hodgman), as polygon
/// vertices (empty when outside).
fn clip_to_box(tri: &[Point3<f64>; 3], lo: &Vector3<f64>, hi: &Vector3<f64>) -> Vec<Point3<f64>> {
    let mut poly: Vec<Point3<f64>> = tri.to_vec();
    for axis in 0..3 {
        for (bound, keep_below) in [(lo[axis], false), (hi[axis], true)] {
            if poly.is_empty() {
                return poly;
            }
            let inside = |p: &Point3<f64>| {
                if keep_below {
                    p[axis] <= bound
                } else {
                    p[axis] >= bound
                }
            };
            let mut next = Vec::with_capacity(poly.len() + 2);
            for i in 0..poly.len() {
                let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
                let (ia, ib) = (inside(&a), inside(&b));
                if ia {
                    next.push(a);
                }
                if ia != ib {
                    let t = (bound - a[axis]) / (b[axis] - a[axis]);
                    let mut p = a + (b - a) * t;
                    p[axis] = bound;
                    next.push(p);
                }
            }
            poly = next;
        }
    }
    poly
}

/// k clusters of the points (Lloyd's iterations from farthest-point seeds; deterministic), as
/// lists of point indices.
fn kmeans(pts: &[Vector3<f64>], k: usize) -> Vec<Vec<usize>> {
    let mut centres = vec![pts[0]];
    while centres.len() < k {
        let far = (0..pts.len())
            .max_by(|&a, &b| {
                let d = |i: usize| {
                    centres
                        .iter()
                        .map(|c| (pts[i] - c).norm_squared())
                        .fold(f64::INFINITY, f64::min)
                };
                d(a).total_cmp(&d(b))
            })
            .expect("points");
        centres.push(pts[far]);
    }
    let mut assign = vec![0usize; pts.len()];
    for _ in 0..KMEANS_ITERATIONS {
        for (i, p) in pts.iter().enumerate() {
            assign[i] = (0..k)
                .min_by(|&a, &b| {
                    (p - centres[a])
                        .norm_squared()
                        .total_cmp(&(p - centres[b]).norm_squared())
                })
                .expect("k > 0");
        }
        let mut sum = vec![Vector3::zeros(); k];
        let mut count = vec![0usize; k];
        for (i, &a) in assign.iter().enumerate() {
            sum[a] += pts[i];
            count[a] += 1;
        }
        for c in 0..k {
            if count[c] > 0 {
                centres[c] = sum[c] / count[c] as f64;
            }
        }
    }
    let mut out = vec![Vec::new(); k];
    for (i, &a) in assign.iter().enumerate() {
        out[a].push(i);
    }
    out
}

/// Lloyd iterations of the proxies' clustering.
const KMEANS_ITERATIONS: usize = 12;

/// The distinct vertices of the given triangles.
pub(crate) fn used_vertices(mesh: &LinkMesh, tris: &[usize]) -> Vec<Point3<f64>> {
    let mut idx: Vec<u32> = tris.iter().flat_map(|&t| mesh.triangles[t]).collect();
    idx.sort_unstable();
    idx.dedup();
    idx.into_iter().map(|i| mesh.vertices[i as usize]).collect()
}

/// The vertices of the convex hull (all points when the hull is degenerate).
fn hull_points(pts: &[Point3<f64>]) -> Vec<Point3<f64>> {
    if pts.len() < 8 {
        return pts.to_vec();
    }
    match parry3d_f64::transformation::try_convex_hull(pts) {
        Ok((v, _)) if v.len() >= 4 => v,
        _ => pts.to_vec(),
    }
}

/// Volume of the convex hull of `pts` (0 when degenerate).
pub fn hull_volume(pts: &[Point3<f64>]) -> f64 {
    if pts.len() < 4 {
        return 0.0;
    }
    match parry3d_f64::transformation::try_convex_hull(pts) {
        Ok((vertices, triangles)) => LinkMesh {
            vertices,
            triangles,
        }
        .volume(),
        Err(_) => 0.0,
    }
}

/// Principal axes (columns, by decreasing variance) and the centroid.
fn principal_axes(pts: &[Point3<f64>]) -> (Matrix3<f64>, Vector3<f64>) {
    let n = pts.len().max(1) as f64;
    let c = pts.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / n;
    let mut cov = Matrix3::zeros();
    for p in pts {
        let d = p.coords - c;
        cov += d * d.transpose();
    }
    let e = SymmetricEigen::new(cov / n);
    let mut idx = [0usize, 1, 2];
    idx.sort_by(|&a, &b| e.eigenvalues[b].total_cmp(&e.eigenvalues[a]));
    let mut m = Matrix3::from_columns(&[
        e.eigenvectors.column(idx[0]).into_owned(),
        e.eigenvectors.column(idx[1]).into_owned(),
        e.eigenvectors.column(idx[2]).into_owned(),
    ]);
    // A right-handed frame.
    if m.determinant() < 0.0 {
        let c2 = -m.column(2);
        m.set_column(2, &c2);
    }
    (m, c)
}

/// The best of the capsules along the candidate axes, or a box where its volume is below
/// `box_preference` of the capsule's.
fn fit_piece(pts: &[Point3<f64>], box_preference: f64) -> Primitive {
    let (axes, _) = principal_axes(pts);
    let mut dirs: Vec<Vector3<f64>> = (0..3).map(|i| axes.column(i).into_owned()).collect();
    dirs.extend([Vector3::x(), Vector3::y(), Vector3::z()]);
    let mut best: Option<(Primitive, f64)> = None;
    for d in dirs {
        if let Some(c) = capsule_along(pts, &d) {
            let v = primitive_volume(&c);
            if best.as_ref().is_none_or(|(_, bv)| v < *bv) {
                best = Some((c, v));
            }
        }
    }
    let (cap, cap_vol) = best.expect("at least one point");
    // Boxes in the principal frame and in the link frame.
    let bx = [box_in(pts, &axes), box_in(pts, &Matrix3::identity())]
        .into_iter()
        .min_by(|a, b| primitive_volume(a).total_cmp(&primitive_volume(b)))
        .expect("two boxes");
    if primitive_volume(&bx) < box_preference * cap_vol {
        bx
    } else {
        cap
    }
}

/// The box enclosing `pts` in the frame whose columns are `axes`.
fn box_in(pts: &[Point3<f64>], axes: &Matrix3<f64>) -> Primitive {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for p in pts {
        let x = axes.tr_mul(&p.coords);
        lo = lo.inf(&x);
        hi = hi.sup(&x);
    }
    let centre = axes * ((lo + hi) * 0.5);
    let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*axes));
    Primitive::Cuboid {
        pose: Isometry3::from_parts(Translation3::from(centre), rot),
        half: (hi - lo) * 0.5 + Vector3::repeat(FIT_SLACK),
    }
}

/// The smallest-volume capsule with axis direction `u` (unit) through the centre of the smallest
/// circle enclosing the points' projections across `u`.
fn capsule_along(pts: &[Point3<f64>], u: &Vector3<f64>) -> Option<Primitive> {
    let u = u.try_normalize(1e-12)?;
    let e1 = if u.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let e1 = (e1 - u * u.dot(&e1)).normalize();
    let e2 = u.cross(&e1);
    let proj: Vec<Vector2<f64>> = pts
        .iter()
        .map(|p| Vector2::new(p.coords.dot(&e1), p.coords.dot(&e2)))
        .collect();
    let (c2, _) = min_enclosing_circle(&proj);
    let s: Vec<f64> = pts.iter().map(|p| p.coords.dot(&u)).collect();
    let rho: Vec<f64> = proj.iter().map(|p| (p - c2).norm()).collect();
    let rho_max = rho.iter().copied().fold(0.0, f64::max);
    let (smin, smax) = s
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    // Axis interval for radius r: t1 = max(s - h), t0 = min(s + h), h = sqrt(r^2 - rho^2).
    let interval = |r: f64| {
        let (mut t0, mut t1) = (f64::INFINITY, f64::NEG_INFINITY);
        for (si, ri) in s.iter().zip(&rho) {
            let h = (r * r - ri * ri).max(0.0).sqrt();
            t0 = t0.min(si + h);
            t1 = t1.max(si - h);
        }
        (t0, t1)
    };
    let volume = |r: f64| {
        let (t0, t1) = interval(r);
        let l = (t1 - t0).max(0.0);
        std::f64::consts::PI * r * r * (l + 4.0 / 3.0 * r)
    };
    // The radius runs from the projections' circle to the sphere that needs no axis.
    let r_hi = rho_max.max(1e-9) + 0.5 * (smax - smin) + 1e-9;
    let r_lo = rho_max.max(1e-9);
    const SAMPLES: usize = 32;
    let at = |i: usize| r_lo + (r_hi - r_lo) * (i as f64 / SAMPLES as f64).powi(2);
    let mut bi = 0;
    let mut bv = f64::INFINITY;
    for i in 0..=SAMPLES {
        let v = volume(at(i));
        if v < bv {
            (bi, bv) = (i, v);
        }
    }
    // Golden-section refinement between the neighbours of the best sample.
    let (mut a, mut b) = (at(bi.saturating_sub(1)), at((bi + 1).min(SAMPLES)));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..30 {
        let (x1, x2) = (b - g * (b - a), a + g * (b - a));
        if volume(x1) < volume(x2) {
            b = x2;
        } else {
            a = x1;
        }
    }
    let r = 0.5 * (a + b);
    let (t0, t1) = interval(r);
    let (t0, t1) = if t0 <= t1 {
        (t0, t1)
    } else {
        let m = 0.5 * (t0 + t1);
        (m, m)
    };
    let base = e1 * c2.x + e2 * c2.y;
    Some(Primitive::Capsule {
        a: Point3::from(base + u * t0),
        b: Point3::from(base + u * t1),
        radius: r + FIT_SLACK,
    })
}

/// Smallest circle enclosing the points (Welzl's algorithm, iterative, deterministic order).
fn min_enclosing_circle(p: &[Vector2<f64>]) -> (Vector2<f64>, f64) {
    if p.is_empty() {
        return (Vector2::zeros(), 0.0);
    }
    // A fixed pseudo-random order (expected linear time without a random source).
    let mut pts = p.to_vec();
    let mut rng = crate::math::XorShift(0x9E37_79B9_7F4A_7C15);
    for i in (1..pts.len()).rev() {
        pts.swap(i, (rng.next_u64() % (i as u64 + 1)) as usize);
    }
    let inside =
        |c: &Vector2<f64>, r: f64, q: &Vector2<f64>| (q - c).norm() <= r * (1.0 + 1e-12) + 1e-15;
    let (mut c, mut r) = (pts[0], 0.0);
    for i in 1..pts.len() {
        if inside(&c, r, &pts[i]) {
            continue;
        }
        (c, r) = (pts[i], 0.0);
        for j in 0..i {
            if inside(&c, r, &pts[j]) {
                continue;
            }
            c = (pts[i] + pts[j]) * 0.5;
            r = (pts[i] - c).norm();
            for k in 0..j {
                if inside(&c, r, &pts[k]) {
                    continue;
                }
                (c, r) = circumcircle(&pts[i], &pts[j], &pts[k]);
            }
        }
    }
    // Every point is within r up to rounding: take the exact maximum.
    let r = pts.iter().map(|q| (q - c).norm()).fold(0.0, f64::max);
    (c, r)
}

fn circumcircle(a: &Vector2<f64>, b: &Vector2<f64>, c: &Vector2<f64>) -> (Vector2<f64>, f64) {
    let (bx, by) = (b.x - a.x, b.y - a.y);
    let (cx, cy) = (c.x - a.x, c.y - a.y);
    let d = 2.0 * (bx * cy - by * cx);
    if d.abs() < 1e-300 {
        // Collinear: the circle on the farthest pair.
        let pairs = [(a, b), (a, c), (b, c)];
        let (p, q) = pairs
            .into_iter()
            .max_by(|x, y| (x.0 - x.1).norm().total_cmp(&(y.0 - y.1).norm()))
            .unwrap();
        let m = (p + q) * 0.5;
        return (m, (p - m).norm());
    }
    let (b2, c2) = (bx * bx + by * by, cx * cx + cy * cy);
    let ux = (cy * b2 - by * c2) / d;
    let uy = (bx * c2 - cx * b2) / d;
    let centre = Vector2::new(a.x + ux, a.y + uy);
    (centre, (ux * ux + uy * uy).sqrt())
}

/// Signed distance from a point to a primitive's surface (negative inside), for the enclosure
/// checks of the tests and `robot show`.
pub fn point_primitive_distance(p: &Point3<f64>, prim: &Primitive) -> f64 {
    match prim {
        Primitive::Capsule { a, b, radius } => {
            let d = b - a;
            let dd = d.norm_squared();
            let t = if dd > 0.0 {
                ((p - a).dot(&d) / dd).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (p - (a + d * t)).norm() - radius
        }
        Primitive::Cuboid { pose, half } => {
            let x = pose.inverse_transform_point(p).coords;
            let q = x.abs() - half;
            q.sup(&Vector3::zeros()).norm() + q.max().min(0.0)
        }
        Primitive::Cylinder {
            pose,
            half_height,
            radius,
        } => {
            let x = pose.inverse_transform_point(p).coords;
            let dr = (x.x * x.x + x.y * x.y).sqrt() - radius;
            let dz = x.z.abs() - half_height;
            let o = Vector2::new(dr.max(0.0), dz.max(0.0)).norm();
            o + dr.max(dz).min(0.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn box_mesh(h: Vector3<f64>, pose: Isometry3<f64>) -> LinkMesh {
        let mut vertices = Vec::new();
        for i in 0..8 {
            let s = |b: usize| if i >> b & 1 == 1 { 1.0 } else { -1.0 };
            vertices.push(pose * Point3::new(s(0) * h.x, s(1) * h.y, s(2) * h.z));
        }
        let f = |a, b, c, d| [[a, b, c], [a, c, d]];
        let mut triangles = Vec::new();
        for q in [
            f(0, 1, 3, 2),
            f(4, 6, 7, 5),
            f(0, 4, 5, 1),
            f(2, 3, 7, 6),
            f(0, 2, 6, 4),
            f(1, 5, 7, 3),
        ] {
            triangles.extend(q);
        }
        LinkMesh {
            vertices,
            triangles,
        }
    }

    #[test]
    fn the_smallest_circle_passes_through_its_defining_points() {
        let p = [
            Vector2::new(0.0, 0.0),
            Vector2::new(2.0, 0.0),
            Vector2::new(1.0, 0.2),
            Vector2::new(1.0, -0.3),
        ];
        let (c, r) = min_enclosing_circle(&p);
        assert!(
            (c - Vector2::new(1.0, 0.0)).norm() < 1e-12 && (r - 1.0).abs() < 1e-12,
            "{c} {r}"
        );
    }

    #[test]
    fn a_long_box_gets_proxies_that_enclose_it_and_are_near_the_best_capsule() {
        let pose = Isometry3::new(Vector3::new(0.1, -0.2, 0.3), Vector3::new(0.3, 0.5, -0.2));
        let m = box_mesh(Vector3::new(0.02, 0.025, 0.12), pose);
        let fit = fit_proxies(&m).unwrap();
        for v in &m.vertices {
            let d = fit
                .primitives
                .iter()
                .map(|p| point_primitive_distance(v, p))
                .fold(f64::INFINITY, f64::min);
            assert!(d <= 0.0, "vertex {v} outside the proxies by {d}");
        }
        assert!((fit.hull_volume - 8.0 * 0.02 * 0.025 * 0.12).abs() < 1e-9);
        // The smallest capsule along the box's long axis: segment half-length h, radius reaching
        // the far corners, sqrt(rc^2 + (0.12 - h)^2) with rc the cross-section's half diagonal.
        let rc = (0.02f64.powi(2) + 0.025f64.powi(2)).sqrt();
        let best = (0..=1200)
            .map(|i| {
                let h = 0.12 * i as f64 / 1200.0;
                let r = (rc * rc + (0.12 - h).powi(2)).sqrt();
                std::f64::consts::PI * r * r * 2.0 * h
                    + 4.0 / 3.0 * std::f64::consts::PI * r.powi(3)
            })
            .fold(f64::INFINITY, f64::min);
        assert!(
            fit.proxy_volume <= 1.03 * best,
            "{} vs the best capsule's {best}",
            fit.proxy_volume
        );
    }
}
