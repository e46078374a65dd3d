//! Sampling for a controller: an interpolant through the path points, retimed to the limits, sampled
//! at a fixed rate with positions, velocities and accelerations that agree.
//!
//! **Interpolant.** Per joint, a *clamped cubic spline* with zero end velocities (the robot starts and
//! ends at rest): C² (continuous accelerations), through every path point. A cubic spline can
//! overshoot between path points, and joints that rest at a limit (an open hand sits at its upper
//! limit, 0) would then leave it. Each segment's extrema are checked analytically; a joint whose
//! spline leaves its position limits anywhere is interpolated instead by the shape-preserving
//! piecewise cubic Hermite interpolant (PCHIP, Fritsch-Carlson slopes, zero end slopes), which stays
//! within the range of the two path points of every segment, hence within the limits. That joint is C¹
//! only (its acceleration may jump at path points, and stays bounded); [`Sampled::shape_preserving`]
//! names those joints.
//!
//! **Retiming.** Velocities (quadratic per segment) and accelerations (linear per segment) are maximised
//! exactly per segment. If any joint exceeds its velocity limit (or acceleration limit, when the
//! limits give them), time is slowed down uniformly by the smallest factor that brings every joint
//! within: `k = max(1, max_j |v_j| / v_max_j, sqrt(max_j |a_j| / a_max_j))` (times `× k`, velocities
//! `/ k`, accelerations `/ k²`). [`Sampled::time_scale`] is `k` (1 when nothing was retimed).
//!
//! **Samples.** At `t = m / rate` from 0 (the first path point) while `t` is within the retimed
//! duration, plus the last path point when it does not fall on that grid (so the last interval may be
//! shorter); times are strictly increasing.

use super::{ExportError, Limits, Trajectory};

/// Largest number of samples one export produces.
pub const MAX_SAMPLES: usize = 200_000;
/// Smallest and largest sampling rate (Hz).
pub const MIN_RATE: f64 = 1.0;
pub const MAX_RATE: f64 = 1000.0;

/// Tolerance of the position-limit checks of the path points and the spline (rad).
const LIMIT_TOL: f64 = 1e-9;

/// The resampled trajectory.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Sampled {
    pub joint_names: Vec<String>,
    /// Sampling rate (Hz).
    pub rate: f64,
    /// Uniform slow-down applied to the path points' times to respect the limits (1: none).
    pub time_scale: f64,
    /// Whether acceleration limits were enforced (false: the robot model gives none).
    pub acceleration_limited: bool,
    /// Joints interpolated shape-preserving (C¹) because their spline left a position limit.
    pub shape_preserving: Vec<String>,
    /// The path points' times after retiming, from 0 (s).
    pub knot_times: Vec<f64>,
    /// Sample times from 0 (s), strictly increasing.
    pub times: Vec<f64>,
    /// rad, rad/s, rad/s²: one row per sample.
    pub positions: Vec<Vec<f64>>,
    pub velocities: Vec<Vec<f64>>,
    pub accelerations: Vec<Vec<f64>>,
}

/// One joint's piecewise cubic: on segment `i`, `a + b u + c u² + d u³` with `u = t - t_i`.
#[derive(Debug, Clone)]
pub struct Piecewise {
    pub knots: Vec<f64>,
    pub coef: Vec<[f64; 4]>,
}

impl Piecewise {
    fn segment(&self, t: f64) -> (usize, f64) {
        let n = self.coef.len();
        // The last knot's segment is the last one.
        let i = match self
            .knots
            .binary_search_by(|k| k.partial_cmp(&t).unwrap_or(std::cmp::Ordering::Less))
        {
            Ok(i) => i.min(n - 1),
            Err(0) => 0,
            Err(i) => (i - 1).min(n - 1),
        };
        (i, t - self.knots[i])
    }

    /// Position, velocity and acceleration at `t` (in the knots' time).
    pub fn eval(&self, t: f64) -> [f64; 3] {
        let (i, u) = self.segment(t);
        let [a, b, c, d] = self.coef[i];
        [
            a + u * (b + u * (c + u * d)),
            b + u * (2.0 * c + u * 3.0 * d),
            2.0 * c + 6.0 * d * u,
        ]
    }

    /// Smallest and largest position over the whole interpolant.
    pub fn range(&self) -> (f64, f64) {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for (i, &[a, b, c, d]) in self.coef.iter().enumerate() {
            let h = self.knots[i + 1] - self.knots[i];
            let p = |u: f64| a + u * (b + u * (c + u * d));
            let mut take = |u: f64| {
                if (0.0..=h).contains(&u) {
                    let v = p(u);
                    lo = lo.min(v);
                    hi = hi.max(v);
                }
            };
            take(0.0);
            take(h);
            // p'(u) = b + 2c u + 3d u².
            for u in quadratic_roots(3.0 * d, 2.0 * c, b) {
                take(u);
            }
        }
        (lo, hi)
    }

    /// Largest |velocity| and |acceleration| over the whole interpolant.
    pub fn peaks(&self) -> (f64, f64) {
        let mut vmax = 0.0f64;
        let mut amax = 0.0f64;
        for (i, &[_, b, c, d]) in self.coef.iter().enumerate() {
            let h = self.knots[i + 1] - self.knots[i];
            let v = |u: f64| b + u * (2.0 * c + u * 3.0 * d);
            vmax = vmax.max(v(0.0).abs()).max(v(h).abs());
            if d != 0.0 {
                let u = -c / (3.0 * d);
                if (0.0..=h).contains(&u) {
                    vmax = vmax.max(v(u).abs());
                }
            }
            amax = amax.max((2.0 * c).abs()).max((2.0 * c + 6.0 * d * h).abs());
        }
        (vmax, amax)
    }
}

/// Real roots of `a x² + b x + c` (of `b x + c` when `a` is 0).
fn quadratic_roots(a: f64, b: f64, c: f64) -> Vec<f64> {
    if a == 0.0 {
        return if b != 0.0 { vec![-c / b] } else { vec![] };
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return vec![];
    }
    let s = disc.sqrt();
    // Numerically stable pair.
    let q = -0.5 * (b + b.signum() * s);
    let mut r = vec![q / a];
    if q != 0.0 {
        r.push(c / q);
    }
    r
}

/// The clamped cubic spline (zero end velocities) through `(t, y)`.
pub fn clamped_cubic(t: &[f64], y: &[f64]) -> Piecewise {
    let n = t.len() - 1; // segments
    let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let slope: Vec<f64> = (0..n).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
    // Second derivatives M_0..M_n: tridiagonal system, Thomas algorithm.
    let m = n + 1;
    let mut sub = vec![0.0; m];
    let mut diag = vec![0.0; m];
    let mut sup = vec![0.0; m];
    let mut rhs = vec![0.0; m];
    diag[0] = 2.0 * h[0];
    sup[0] = h[0];
    rhs[0] = 6.0 * slope[0];
    for i in 1..n {
        sub[i] = h[i - 1];
        diag[i] = 2.0 * (h[i - 1] + h[i]);
        sup[i] = h[i];
        rhs[i] = 6.0 * (slope[i] - slope[i - 1]);
    }
    sub[n] = h[n - 1];
    diag[n] = 2.0 * h[n - 1];
    rhs[n] = -6.0 * slope[n - 1];
    for i in 1..m {
        let w = sub[i] / diag[i - 1];
        diag[i] -= w * sup[i - 1];
        rhs[i] -= w * rhs[i - 1];
    }
    let mut mm = vec![0.0; m];
    mm[n] = rhs[n] / diag[n];
    for i in (0..n).rev() {
        mm[i] = (rhs[i] - sup[i] * mm[i + 1]) / diag[i];
    }
    let coef = (0..n)
        .map(|i| {
            [
                y[i],
                slope[i] - h[i] * (2.0 * mm[i] + mm[i + 1]) / 6.0,
                mm[i] / 2.0,
                (mm[i + 1] - mm[i]) / (6.0 * h[i]),
            ]
        })
        .collect();
    Piecewise {
        knots: t.to_vec(),
        coef,
    }
}

/// The shape-preserving piecewise cubic Hermite interpolant (Fritsch-Carlson slopes as in Fritsch &
/// Butland 1984 for uneven spacing; zero end slopes) through `(t, y)`: every segment stays within the
/// range of its two path points.
pub fn pchip(t: &[f64], y: &[f64]) -> Piecewise {
    let n = t.len() - 1;
    let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let delta: Vec<f64> = (0..n).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
    let mut m = vec![0.0; n + 1];
    for i in 1..n {
        let (d0, d1) = (delta[i - 1], delta[i]);
        if d0 * d1 > 0.0 {
            let w1 = 2.0 * h[i] + h[i - 1];
            let w2 = h[i] + 2.0 * h[i - 1];
            m[i] = (w1 + w2) / (w1 / d0 + w2 / d1);
        }
    }
    let coef = (0..n)
        .map(|i| {
            let (hi, d) = (h[i], delta[i]);
            [
                y[i],
                m[i],
                (3.0 * d - 2.0 * m[i] - m[i + 1]) / hi,
                (m[i] + m[i + 1] - 2.0 * d) / (hi * hi),
            ]
        })
        .collect();
    Piecewise {
        knots: t.to_vec(),
        coef,
    }
}

/// Checks a sampling rate (Hz).
pub fn check_rate(rate: f64) -> Result<(), ExportError> {
    if !(rate.is_finite() && (MIN_RATE..=MAX_RATE).contains(&rate)) {
        return Err(ExportError::Parameter {
            parameter: "rate",
            message: format!("must be a number of Hz between {MIN_RATE} and {MAX_RATE}, is {rate}"),
        });
    }
    Ok(())
}

/// Per joint, the interpolant through the path points (times from the first path point), and
/// whether it is the shape-preserving one.
pub fn interpolants(
    traj: &Trajectory,
    limits: &Limits,
) -> Result<Vec<(Piecewise, bool)>, ExportError> {
    traj.check()?;
    let dof = traj.joint_names.len();
    if limits.lower.len() != dof || limits.upper.len() != dof || limits.velocity.len() != dof {
        return Err(ExportError::Trajectory(format!(
            "limits for {} joints, the trajectory has {dof}",
            limits.lower.len()
        )));
    }
    let t0 = traj.times[0];
    let t: Vec<f64> = traj.times.iter().map(|x| x - t0).collect();
    let mut out = Vec::with_capacity(dof);
    for j in 0..dof {
        let y: Vec<f64> = traj.positions.iter().map(|r| r[j]).collect();
        let (lo, hi) = (limits.lower[j], limits.upper[j]);
        for (k, &v) in y.iter().enumerate() {
            if v < lo - LIMIT_TOL || v > hi + LIMIT_TOL {
                return Err(ExportError::PositionLimit {
                    joint: traj.joint_names[j].clone(),
                    time: t[k],
                    value: v,
                    lower: lo,
                    upper: hi,
                    unit: "rad",
                });
            }
        }
        let spline = clamped_cubic(&t, &y);
        let (smin, smax) = spline.range();
        if smin >= lo - LIMIT_TOL && smax <= hi + LIMIT_TOL {
            out.push((spline, false));
        } else {
            out.push((pchip(&t, &y), true));
        }
    }
    Ok(out)
}

/// The uniform slow-down that brings every interpolant within the velocity (and acceleration, when
/// given) limits: 1 when they already are.
pub fn time_scale(pieces: &[(Piecewise, bool)], limits: &Limits) -> f64 {
    let mut k = 1.0f64;
    for (j, (p, _)) in pieces.iter().enumerate() {
        let (v, a) = p.peaks();
        let vl = limits.velocity[j];
        if vl > 0.0 && vl.is_finite() {
            k = k.max(v / vl);
        }
        if let Some(al) = limits.acceleration.as_ref().map(|a| a[j]) {
            if al > 0.0 && al.is_finite() {
                k = k.max((a / al).sqrt());
            }
        }
    }
    if k > 1.0 {
        // A hair slower, so that rounding never puts a peak above its limit.
        k * (1.0 + 1e-9)
    } else {
        1.0
    }
}

/// Resamples `traj` at `rate` Hz within `limits` (see the module's documentation).
pub fn sample(traj: &Trajectory, limits: &Limits, rate: f64) -> Result<Sampled, ExportError> {
    check_rate(rate)?;
    let pieces = interpolants(traj, limits)?;
    let k = time_scale(&pieces, limits);
    let t0 = traj.times[0];
    let knot_times: Vec<f64> = traj.times.iter().map(|t| (t - t0) * k).collect();
    let duration = *knot_times.last().unwrap_or(&0.0);
    let steps = (duration * rate + 1e-9).floor();
    if !(steps.is_finite() && steps < MAX_SAMPLES as f64) {
        return Err(ExportError::Parameter {
            parameter: "rate",
            message: format!(
                "{rate} Hz over {duration:.3} s gives more than {MAX_SAMPLES} samples; ask a lower rate"
            ),
        });
    }
    let steps = steps as usize;
    let mut times: Vec<f64> = (0..=steps).map(|m| m as f64 / rate).collect();
    if duration - times[steps] > 1e-6 {
        times.push(duration);
    } else {
        times[steps] = duration;
    }
    let dof = pieces.len();
    let mut positions = Vec::with_capacity(times.len());
    let mut velocities = Vec::with_capacity(times.len());
    let mut accelerations = Vec::with_capacity(times.len());
    for &tau in &times {
        let t = (tau / k).min(traj.times[traj.times.len() - 1] - t0);
        let mut p = Vec::with_capacity(dof);
        let mut v = Vec::with_capacity(dof);
        let mut a = Vec::with_capacity(dof);
        for (j, (pc, _)) in pieces.iter().enumerate() {
            let [x, dx, ddx] = pc.eval(t);
            // Within the limits by construction; the clamp only removes rounding (1e-9 rad).
            p.push(x.clamp(limits.lower[j], limits.upper[j]));
            v.push(dx / k);
            a.push(ddx / (k * k));
        }
        positions.push(p);
        velocities.push(v);
        accelerations.push(a);
    }
    // At rest at both ends: exactly (the spline's end slopes are 0 up to rounding, 1e-17).
    if let Some(row) = velocities.first_mut() {
        row.fill(0.0);
    }
    if let Some(row) = velocities.last_mut() {
        row.fill(0.0);
    }
    Ok(Sampled {
        joint_names: traj.joint_names.clone(),
        rate,
        time_scale: k,
        acceleration_limited: limits.acceleration.is_some(),
        shape_preserving: pieces
            .iter()
            .zip(&traj.joint_names)
            .filter(|((_, sp), _)| *sp)
            .map(|(_, n)| n.clone())
            .collect(),
        knot_times,
        times,
        positions,
        velocities,
        accelerations,
    })
}
