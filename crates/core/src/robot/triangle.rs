//! Closed-form distance of two triangles, for the mesh verdict's leaf pairs (a generic GJK on two
//! triangles costs several times more, and the verdict runs it thousands of times per path).
//!
//! Two triangles intersect exactly when an edge of one crosses the other (non-coplanar case: the
//! intersection segment's ends lie on edges) or, coplanar, when edges cross or a vertex lies
//! inside the other; otherwise their closest points are a vertex against the other's face or an
//! edge against an edge, so the distance is the least of 6 point-triangle and 9 segment-segment
//! distances (Ericson, *Real-Time Collision Detection*, 5.1.5 and 5.1.9).

use nalgebra::{Point3, Vector3};

type P = Point3<f64>;

/// Distance of triangles `a` and `b` (0 when they touch or intersect).
pub fn triangle_distance(a: &[P; 3], b: &[P; 3]) -> f64 {
    triangle_distance_sq(a, b).sqrt()
}

/// Squared [`triangle_distance`].
pub fn triangle_distance_sq(a: &[P; 3], b: &[P; 3]) -> f64 {
    for i in 0..3 {
        let j = (i + 1) % 3;
        if segment_crosses_triangle(&a[i], &a[j], b) || segment_crosses_triangle(&b[i], &b[j], a) {
            return 0.0;
        }
    }
    let mut best = f64::INFINITY;
    for p in a {
        best = best.min((closest_on_triangle(p, b) - p).norm_squared());
    }
    for p in b {
        best = best.min((closest_on_triangle(p, a) - p).norm_squared());
    }
    for i in 0..3 {
        let (a0, a1) = (&a[i], &a[(i + 1) % 3]);
        for k in 0..3 {
            best = best.min(segment_segment_sq(a0, a1, &b[k], &b[(k + 1) % 3]));
        }
    }
    best
}

/// Whether segment `p`-`q` meets triangle `t` at a point interior to both (Möller-Trumbore with
/// the parameter in [0, 1]); a segment parallel to the triangle's plane does not count (its
/// contacts are found by the vertex and edge distances).
fn segment_crosses_triangle(p: &P, q: &P, t: &[P; 3]) -> bool {
    let d = q - p;
    let (e1, e2) = (t[1] - t[0], t[2] - t[0]);
    let h = d.cross(&e2);
    let det = e1.dot(&h);
    let scale = e1.norm() * e2.norm() * d.norm();
    if det.abs() <= 1e-12 * scale || scale == 0.0 {
        return false;
    }
    let inv = 1.0 / det;
    let s = p - t[0];
    let u = inv * s.dot(&h);
    if !(0.0..=1.0).contains(&u) {
        return false;
    }
    let qv = s.cross(&e1);
    let v = inv * d.dot(&qv);
    if v < 0.0 || u + v > 1.0 {
        return false;
    }
    let w = inv * e2.dot(&qv);
    (0.0..=1.0).contains(&w)
}

/// The point of triangle `t` closest to `p` (Ericson 5.1.5, by Voronoi regions).
pub fn closest_on_triangle(p: &P, t: &[P; 3]) -> P {
    let (a, b, c) = (&t[0], &t[1], &t[2]);
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return *a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
    if d3 >= 0.0 && d4 <= d3 {
        return *b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
    if d6 >= 0.0 && d5 <= d6 {
        return *c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = va + vb + vc;
    if denom.abs() < f64::MIN_POSITIVE {
        // A degenerate (zero-area) triangle: its edges are covered by the segment distances.
        return *a;
    }
    let (v, w) = (vb / denom, vc / denom);
    a + ab * v + ac * w
}

/// Squared distance of segments `p1`-`q1` and `p2`-`q2` (Ericson 5.1.9).
fn segment_segment_sq(p1: &P, q1: &P, p2: &P, q2: &P) -> f64 {
    let (d1, d2, r): (Vector3<f64>, Vector3<f64>, Vector3<f64>) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.norm_squared(), d2.norm_squared(), d2.dot(&r));
    let eps = 1e-30;
    let (s, t);
    if a <= eps && e <= eps {
        return r.norm_squared();
    }
    if a <= eps {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(&r);
        if e <= eps {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let s0 = if denom > 0.0 {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            } else {
                t = t0;
                s = s0;
            }
        }
    }
    ((p1 + d1 * s) - (p2 + d2 * t)).norm_squared()
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::query;
    use parry3d_f64::shape::Triangle;
    use proptest::prelude::*;

    fn reference(a: &[P; 3], b: &[P; 3]) -> f64 {
        let id = nalgebra::Isometry3::identity();
        let (ta, tb) = (
            Triangle::new(a[0], a[1], a[2]),
            Triangle::new(b[0], b[1], b[2]),
        );
        if query::intersection_test(&id, &ta, &id, &tb).unwrap() {
            0.0
        } else {
            query::distance(&id, &ta, &id, &tb).unwrap()
        }
    }

    fn tri() -> impl Strategy<Value = [P; 3]> {
        proptest::array::uniform3(proptest::array::uniform3(-1.0f64..1.0))
            .prop_map(|v| v.map(|c| P::new(c[0], c[1], c[2])))
    }

    #[test]
    fn parallel_triangles_a_known_distance_apart() {
        let a = [
            P::new(0.0, 0.0, 0.0),
            P::new(1.0, 0.0, 0.0),
            P::new(0.0, 1.0, 0.0),
        ];
        let b = a.map(|p| p + Vector3::new(0.1, 0.1, 0.25));
        assert!((triangle_distance(&a, &b) - 0.25).abs() < 1e-12);
        // Crossing: b's edge pierces a.
        let c = [
            P::new(0.2, 0.2, -0.5),
            P::new(0.2, 0.2, 0.5),
            P::new(3.0, 3.0, 0.5),
        ];
        assert_eq!(triangle_distance(&a, &c), 0.0);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4000))]
        #[test]
        fn triangle_distance_agrees_with_parry(a in tri(), b in tri(), shift in -1.5f64..1.5) {
            let b = b.map(|p| p + Vector3::new(shift, 0.0, 0.0));
            let r = reference(&a, &b);
            let d = triangle_distance(&a, &b);
            // GJK converges to ~1e-9; the intersection tests may disagree only at grazing contact.
            prop_assert!((d - r).abs() < 1e-6 || (d.min(r) == 0.0 && d.max(r) < 1e-6), "closed form {d}, parry {r}");
        }
    }
}
