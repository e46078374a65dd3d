//! SO(3) and small linear-algebra helpers shared by the whole core (f64 throughout).

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

/// The SO(3) logarithm as a rotation vector (axis * angle, angle in [0, pi]).
///
/// Robust near pi (where the skew part vanishes): there the axis is taken from the symmetric part
/// of the matrix instead.
pub fn log_so3(r: &Matrix3<f64>) -> Vector3<f64> {
    let tr = r.trace();
    let cos = ((tr - 1.0) * 0.5).clamp(-1.0, 1.0);
    let skew = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    );
    let sin = 0.5 * skew.norm();
    let angle = sin.atan2(cos);
    if angle < 1e-8 {
        // First-order: log(R) ~ vee(R - R^T) / 2.
        return skew * 0.5;
    }
    if angle < std::f64::consts::PI - 1e-3 {
        return skew * (angle / (2.0 * sin));
    }
    // Near pi the skew part vanishes; use the symmetric part instead:
    // (R + R^T)/2 = cos I + (1 - cos) a a^T, so a a^T = ((R + R^T)/2 - cos I) / (1 - cos).
    let b = ((r + r.transpose()) * 0.5 - Matrix3::identity() * cos) / (1.0 - cos);
    let d = Vector3::new(b[(0, 0)], b[(1, 1)], b[(2, 2)]);
    let k = if d.x >= d.y && d.x >= d.z {
        0
    } else if d.y >= d.z {
        1
    } else {
        2
    };
    let mut axis = b.column(k).into_owned();
    let n = axis.norm();
    if n < 1e-12 {
        return Vector3::zeros();
    }
    axis /= n;
    // Fix the sign of the axis with the (small) skew part, so the result is continuous.
    if axis.dot(&skew) < 0.0 {
        axis = -axis;
    }
    axis * angle
}

/// The SO(3) exponential of a rotation vector.
pub fn exp_so3(w: &Vector3<f64>) -> Matrix3<f64> {
    Rotation3::new(*w).into_inner()
}

/// Nearest rotation matrix (SVD projection): R <- U diag(1, 1, det(U V^T)) V^T.
pub fn project_so3(m: &Matrix3<f64>) -> Matrix3<f64> {
    let svd = m.svd(true, true);
    let (u, vt) = (svd.u.unwrap(), svd.v_t.unwrap());
    let d = (u * vt).determinant().signum();
    u * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * vt
}

/// Geodesic interpolation R_a Exp(u Log(R_a^T R_b)).
pub fn slerp_so3(a: &Matrix3<f64>, b: &Matrix3<f64>, u: f64) -> Matrix3<f64> {
    a * exp_so3(&(log_so3(&(a.transpose() * b)) * u))
}

/// The geodesic angle between two rotations, in [0, pi].
pub fn rotation_angle(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    log_so3(&(a.transpose() * b)).norm()
}

/// A unit quaternion from `[w, x, y, z]`.
pub fn quat_from_wxyz(q: [f64; 4]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[0], q[1], q[2], q[3]))
}

/// `[w, x, y, z]` of a unit quaternion.
pub fn quat_to_wxyz(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}

/// Skew-symmetric matrix of a vector, so that `skew(a) * b = a x b`.
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_exp_round_trip_including_near_pi() {
        for &(axis, angle) in &[
            (Vector3::new(1.0, 2.0, 3.0), 0.3),
            (Vector3::new(0.0, 0.0, 1.0), 1e-10),
            (Vector3::new(-1.0, 0.5, 0.2), 3.1),
            (Vector3::new(0.3, -0.2, 0.9), std::f64::consts::PI - 1e-6),
        ] {
            let w = axis.normalize() * angle;
            let back = log_so3(&exp_so3(&w));
            assert!((back - w).norm() < 1e-7, "{w:?} -> {back:?}");
        }
    }

    #[test]
    fn projection_returns_a_rotation() {
        let m = Matrix3::new(1.01, 0.02, 0.0, -0.01, 0.99, 0.03, 0.0, -0.02, 1.02);
        let r = project_so3(&m);
        assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-12);
        assert!((r.determinant() - 1.0).abs() < 1e-12);
    }
}

/// A small deterministic generator (xorshift64), for sampling that must reproduce: the
/// allowed-collision matrix's random configurations, the proxy fit's point order.
#[derive(Debug, Clone)]
pub struct XorShift(pub u64);

impl XorShift {
    /// The next raw value.
    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}
