//! Shoulder estimate from the elbow positions (the upper arm is rigid, so the elbow moves on a
//! sphere about the shoulder: centre = shoulder, radius = upper-arm length).
//!
//! Method: an algebraic least-squares sphere fit (linear in the centre c and d = r^2 - |c|^2:
//! `|p|^2 = 2 p.c + d`), refined by a few Gauss-Newton steps on the geometric residuals
//! `|p_k - c| - r`.
//!
//! Degenerate cases. The centre is only determined when the elbow positions span all three
//! directions: an elbow that barely moves, or moves along a line or in a plane (a circle has a whole
//! line of sphere centres), gives no reliable sphere. The fit is rejected when the smallest standard
//! deviation of the centred elbow positions (along the least-spread principal axis) is below
//! [`SphereFitOptions::min_spread`] (default 5 mm), or when the fitted radius lies outside
//! [`SphereFitOptions::radius_range`]. The **fallback** then puts the shoulder straight above the mean
//! elbow position (+z of the data frame, which is "up" both in the torso frame and in the robot's
//! base frame) at the upper-arm length from `body.upper_arm_length` when given, otherwise at the
//! median forearm length (the human upper arm is about as long as the forearm; a crude guess, flagged
//! by [`ShoulderSource::Fallback`]). Nothing checks the upper-arm length against a fallback estimate.

use nalgebra::{Matrix3, Matrix4, SymmetricEigen, Vector3, Vector4};

/// Options of the sphere fit.
#[derive(Debug, Clone, PartialEq)]
pub struct SphereFitOptions {
    /// Smallest standard deviation (m) of the elbow positions along their least-spread principal axis
    /// for the fit to be trusted. Default 0.005 m.
    pub min_spread: f64,
    /// Plausible upper-arm lengths (m); a fit outside is rejected. Default [0.05, 1.0].
    pub radius_range: [f64; 2],
}

impl Default for SphereFitOptions {
    fn default() -> Self {
        SphereFitOptions {
            min_spread: 0.005,
            radius_range: [0.05, 1.0],
        }
    }
}

/// Where a shoulder position came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShoulderSource {
    /// The demonstration recorded it.
    Recorded,
    /// The centre of the sphere fitted to the elbow positions.
    SphereFit,
    /// The degenerate-case fallback (see the module documentation).
    Fallback,
}

/// A fixed shoulder estimate for one arm.
#[derive(Debug, Clone, PartialEq)]
pub struct ShoulderEstimate {
    /// Shoulder position in the data frame (m).
    pub centre: Vector3<f64>,
    /// Upper-arm length (m).
    pub radius: f64,
    /// RMS of `|elbow - centre| - radius` over the frames (m).
    pub rms_residual: f64,
    /// How the estimate was obtained.
    pub source: ShoulderSource,
}

/// Fits a sphere to `points`. Returns `None` in the degenerate cases (see the module documentation).
pub fn fit_sphere(points: &[Vector3<f64>], opts: &SphereFitOptions) -> Option<ShoulderEstimate> {
    if points.len() < 4 {
        return None;
    }
    let n = points.len() as f64;
    let mean = points.iter().sum::<Vector3<f64>>() / n;
    let mut cov = Matrix3::zeros();
    for p in points {
        let d = p - mean;
        cov += d * d.transpose();
    }
    cov /= n;
    // An infinite or NaN covariance (points beyond what f64 squares) is degenerate; nalgebra's
    // eigen-decomposition of it would iterate forever, so it gets a bounded iteration count too.
    if !cov.iter().all(|v| v.is_finite()) {
        return None;
    }
    let eig = SymmetricEigen::try_new(cov, f64::EPSILON, 1000)?;
    let min_var = eig.eigenvalues.min();
    if !(min_var.max(0.0).sqrt() >= opts.min_spread) {
        return None;
    }
    // Algebraic fit on centred coordinates (better conditioned): |q|^2 = 2 q.c' + d.
    let mut ata = Matrix4::zeros();
    let mut atb = Vector4::zeros();
    for p in points {
        let q = p - mean;
        let row = Vector4::new(2.0 * q.x, 2.0 * q.y, 2.0 * q.z, 1.0);
        ata += row * row.transpose();
        atb += row * q.norm_squared();
    }
    let sol = ata.cholesky()?.solve(&atb);
    let mut c = Vector3::new(sol[0], sol[1], sol[2]);
    let r2 = sol[3] + c.norm_squared();
    if !(r2 > 0.0) {
        return None;
    }
    let mut r = r2.sqrt();
    // Gauss-Newton on the geometric residuals e_k = |q_k - c| - r (unknowns c, r).
    for _ in 0..20 {
        let mut h = Matrix4::zeros();
        let mut g = Vector4::zeros();
        for p in points {
            let q = p - mean - c;
            let dist = q.norm();
            if dist < 1e-12 {
                continue;
            }
            let e = dist - r;
            let u = q / dist;
            let j = Vector4::new(-u.x, -u.y, -u.z, -1.0);
            h += j * j.transpose();
            g += j * e;
        }
        let Some(step) = h.cholesky().map(|ch| ch.solve(&(-g))) else {
            break;
        };
        if !step.iter().all(|v| v.is_finite()) {
            break;
        }
        c += Vector3::new(step[0], step[1], step[2]);
        r += step[3];
        if step.norm() < 1e-12 {
            break;
        }
    }
    if !(r.is_finite() && r >= opts.radius_range[0] && r <= opts.radius_range[1]) {
        return None;
    }
    let centre = c + mean;
    let rms = (points
        .iter()
        .map(|p| ((p - centre).norm() - r).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    Some(ShoulderEstimate {
        centre,
        radius: r,
        rms_residual: rms,
        source: ShoulderSource::SphereFit,
    })
}

/// Shoulder estimate of one arm from its elbow and wrist positions: the sphere fit, or the fallback.
/// `upper_arm_length` is the body measurement when given.
pub fn estimate_shoulder(
    elbows: &[Vector3<f64>],
    wrists: &[Vector3<f64>],
    upper_arm_length: Option<f64>,
    opts: &SphereFitOptions,
) -> ShoulderEstimate {
    if let Some(fit) = fit_sphere(elbows, opts) {
        return fit;
    }
    let n = elbows.len().max(1) as f64;
    let mean = elbows.iter().sum::<Vector3<f64>>() / n;
    let radius = upper_arm_length.unwrap_or_else(|| {
        let mut fl: Vec<f64> = elbows
            .iter()
            .zip(wrists)
            .map(|(e, w)| (w - e).norm())
            .collect();
        median(&mut fl).unwrap_or(0.0)
    });
    let centre = mean + Vector3::z() * radius;
    let rms = (elbows
        .iter()
        .map(|p| ((p - centre).norm() - radius).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    ShoulderEstimate {
        centre,
        radius,
        rms_residual: rms,
        source: ShoulderSource::Fallback,
    }
}

/// Fills the shoulders of every arm that has none with its fixed estimate (sphere fit or fallback)
/// and returns how each arm's shoulders were obtained, `[left, right]`. Expects a validated
/// demonstration (shoulders in every frame of an arm or in none).
pub fn fill_missing_shoulders(
    demo: &mut super::Demonstration,
    opts: &SphereFitOptions,
) -> [ShoulderSource; 2] {
    let ua = demo.body.as_ref().and_then(|b| b.upper_arm_length);
    let v = |a: [f64; 3]| Vector3::new(a[0], a[1], a[2]);
    super::Side::BOTH.map(|side| {
        if demo
            .frames
            .first()
            .is_some_and(|f| f.arm(side).shoulder.is_some())
        {
            return ShoulderSource::Recorded;
        }
        let elbows: Vec<_> = demo.frames.iter().map(|f| v(f.arm(side).elbow)).collect();
        let wrists: Vec<_> = demo.frames.iter().map(|f| v(f.arm(side).wrist)).collect();
        let est = estimate_shoulder(&elbows, &wrists, ua, opts);
        let c = [est.centre.x, est.centre.y, est.centre.z];
        for f in &mut demo.frames {
            match side {
                super::Side::Left => f.left.shoulder = Some(c),
                super::Side::Right => f.right.shoulder = Some(c),
            }
        }
        est.source
    })
}

/// Median of finite values (sorts in place); `None` when empty.
pub(crate) fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    let m = v.len() / 2;
    Some(if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sphere_points(c: Vector3<f64>, r: f64, n: usize) -> Vec<Vector3<f64>> {
        // A spread patch of the sphere (about 90 x 80 degrees), as an elbow sweeps.
        (0..n)
            .map(|k| {
                let a = 1.6 * (k as f64 / n as f64) - 0.8;
                let b = 1.4 * ((k * 7 % n) as f64 / n as f64) - 0.7;
                c + r * Vector3::new(a.cos() * b.cos(), a.sin() * b.cos(), -b.sin() - 0.5)
                    .normalize()
            })
            .collect()
    }

    #[test]
    fn sphere_fit_recovers_centre_and_radius_to_1e_9() {
        let c = Vector3::new(0.1, 0.3, 0.4);
        let pts = sphere_points(c, 0.17, 60);
        let fit = fit_sphere(&pts, &SphereFitOptions::default()).expect("fit");
        assert!((fit.centre - c).norm() < 1e-9, "{:?}", fit.centre);
        assert!((fit.radius - 0.17).abs() < 1e-9);
        assert_eq!(fit.source, ShoulderSource::SphereFit);
    }

    #[test]
    fn still_elbow_falls_back_above_the_elbow_at_forearm_length() {
        let e = vec![Vector3::new(0.0, 0.2, 0.1); 30];
        let w = vec![Vector3::new(0.25, 0.2, 0.1); 30];
        let est = estimate_shoulder(&e, &w, None, &SphereFitOptions::default());
        assert_eq!(est.source, ShoulderSource::Fallback);
        assert!((est.radius - 0.25).abs() < 1e-12);
        assert!((est.centre - Vector3::new(0.0, 0.2, 0.35)).norm() < 1e-12);
        let est = estimate_shoulder(&e, &w, Some(0.3), &SphereFitOptions::default());
        assert!((est.radius - 0.3).abs() < 1e-12);
    }

    #[test]
    fn planar_circle_is_degenerate() {
        let pts: Vec<_> = (0..40)
            .map(|k| {
                let a = k as f64 * 0.1;
                Vector3::new(0.2 * a.cos(), 0.2 * a.sin(), 0.0)
            })
            .collect();
        assert!(fit_sphere(&pts, &SphereFitOptions::default()).is_none());
    }
}
