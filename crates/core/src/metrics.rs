//! Similarity metrics between a human demonstration and the robot's motion (paper Section IV-B).
//!
//! - [`discrete_frechet`]: the discrete Fréchet distance of two polygonal curves under any point
//!   distance, by the O(nm) dynamic programme (iterative, two rows of memory).
//! - [`Similarity`]: the block stored in the result document's `similarity`: Fréchet distances of the
//!   absolute trajectories LW, RW, LE, RE (each curve min-max normalised to [0, 1] per axis, separately
//!   for the human and the robot, as the authors did), of the relative trajectories LRW, LEW, REW (m)
//!   and of the wrist orientations LWO, RWO (two ways: the paper's XYZ Euler-angle figure, which wraps,
//!   and the geodesic angle between rotations); mean and max tracking errors (against the reference
//!   tracked) and deviations from the human (wrist pose, elbow direction); a smoothness figure.
//!
//! Feasibility (the success rate) is decided by the dense check in [`crate::retarget`], not here.

use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::math::quat_from_wxyz;
use crate::retarget::ArmTrajectories;

/// Why a metric could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MetricsError {
    #[error("{what}: empty trajectory")]
    Empty { what: String },
    #[error("{what}: {a} points against {b}; the two must have the same number of points")]
    LengthMismatch { what: String, a: usize, b: usize },
    #[error("{what}: non-finite value at point {index}")]
    NonFinite { what: String, index: usize },
    /// A stop request ended the computation (the `_until` variants).
    #[error("stopped before the metrics were computed")]
    Stopped,
}

/// The discrete Fréchet distance between curves `a` and `b` under the point distance `dist`.
///
/// The coupling distance of Eiter and Mannila: c(i, j) = max(d(a_i, b_j), min(c(i-1, j), c(i-1, j-1),
/// c(i, j-1))), computed row by row with two rows of memory (no recursion, O(n m) time, O(m)
/// memory). Returns `None` when either curve is empty.
pub fn discrete_frechet<P, F>(a: &[P], b: &[P], dist: F) -> Option<f64>
where
    F: FnMut(&P, &P) -> f64,
{
    discrete_frechet_until(a, b, dist, &mut || false)
        .ok()
        .flatten()
}

/// [`discrete_frechet`], asking `stop` before every row of the coupling (`b.len()` distances):
/// [`MetricsError::Stopped`] when it said stop (at 3000 points one distance took about 0.1 s).
pub fn discrete_frechet_until<P, F>(
    a: &[P],
    b: &[P],
    mut dist: F,
    stop: &mut dyn FnMut() -> bool,
) -> Result<Option<f64>, MetricsError>
where
    F: FnMut(&P, &P) -> f64,
{
    if a.is_empty() || b.is_empty() {
        return Ok(None);
    }
    let m = b.len();
    let mut prev = vec![0.0f64; m];
    let mut cur = vec![0.0f64; m];
    for (i, ai) in a.iter().enumerate() {
        if stop() {
            return Err(MetricsError::Stopped);
        }
        for (j, bj) in b.iter().enumerate() {
            let d = dist(ai, bj);
            cur[j] = match (i, j) {
                (0, 0) => d,
                (0, _) => cur[j - 1].max(d),
                (_, 0) => prev[0].max(d),
                _ => prev[j].min(prev[j - 1]).min(cur[j - 1]).max(d),
            };
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    Ok(Some(prev[m - 1]))
}

/// Euclidean distance of two 3-vectors.
pub fn euclidean(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Geodesic angle (rad, in [0, pi]) between two rotations given as unit quaternions.
pub fn quat_angle(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    // |<a, b>| handles the double cover (q and -q are the same rotation).
    let dot = (a.w * b.w + a.i * b.i + a.j * b.j + a.k * b.k)
        .abs()
        .min(1.0);
    2.0 * dot.acos()
}

/// An axis whose range is below this (in the curve's units) is treated as not moving: it normalises
/// to 0 instead of blowing noise up to [0, 1].
pub const STILL_AXIS_RANGE: f64 = 1e-6;

/// Min-max normalisation of a curve to [0, 1] per axis (the authors' normalisation of absolute
/// trajectories). An axis that does not move (range below [`STILL_AXIS_RANGE`]) maps to 0.
pub fn normalise_minmax(curve: &[[f64; 3]]) -> Vec<[f64; 3]> {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in curve {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    curve
        .iter()
        .map(|p| {
            let mut out = [0.0; 3];
            for k in 0..3 {
                let range = hi[k] - lo[k];
                out[k] = if range > STILL_AXIS_RANGE {
                    (p[k] - lo[k]) / range
                } else {
                    0.0
                };
            }
            out
        })
        .collect()
}

/// XYZ Euler angles (rad) of a rotation, as the authors used for LWO and RWO: R = Rz(c) Ry(b) Rx(a)
/// (extrinsic x-y-z, i.e. scipy's `as_euler("xyz")`), each angle in (-pi, pi].
pub fn euler_xyz(q: &UnitQuaternion<f64>) -> [f64; 3] {
    let (a, b, c) = q.euler_angles();
    [a, b, c]
}

/// Discrete Fréchet distances between the human's and the robot's trajectories.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrechetDistances {
    /// Absolute wrist and elbow trajectories, each curve min-max normalised to [0, 1] per axis
    /// (dimensionless): the paper's LW, RW, LE, RE.
    pub lw: f64,
    pub rw: f64,
    pub le: f64,
    pub re: f64,
    /// Relative trajectories LW - RW, LE - LW, RE - RW (m), not normalised: the paper's LRW, LEW, REW.
    pub lrw: f64,
    pub lew: f64,
    pub rew: f64,
    /// Wrist orientations under the geodesic angle between rotations (rad, at most pi): the honest
    /// figure.
    pub lwo: f64,
    pub rwo: f64,
    /// Wrist orientations as the authors computed them: XYZ Euler angles compared with the Euclidean
    /// distance (rad). Wraps at +-pi, so values near 2 pi are artefacts; kept for comparison with the
    /// paper's Table I.
    pub lwo_euler: f64,
    pub rwo_euler: f64,
}

/// How closely the robot follows the reference it was asked to track (same path points).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrackingErrors {
    /// Wrist position error over both wrists and all points (m).
    pub wrist_position_mean: f64,
    pub wrist_position_max: f64,
    /// Wrist orientation error, geodesic angle (rad).
    pub wrist_angle_mean: f64,
    pub wrist_angle_max: f64,
    /// Elbow position error (m).
    pub elbow_mean: f64,
    pub elbow_max: f64,
}

/// How far the robot's motion is from the human's (the pre-processed demonstration, wrists
/// translated by paper Eq. 4), point by point: what a viewer compares when a sign is read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HumanDeviation {
    /// Wrist position error over both wrists and all points (m).
    pub wrist_position_mean: f64,
    pub wrist_position_max: f64,
    /// Wrist orientation error, geodesic angle (rad).
    pub wrist_angle_mean: f64,
    pub wrist_angle_max: f64,
    /// Angle between the robot's and the human's wrist-to-elbow directions (rad): the arm's
    /// posture, independent of the forearm lengths (the robot's are 1.4-1.6 times the authors'
    /// scaled human's, so elbow positions cannot match).
    pub elbow_direction_mean: f64,
    pub elbow_direction_max: f64,
}

/// Smoothness of the joint trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Smoothness {
    /// Mean over the interior path points of the squared norm of the joint jerk (third time derivative
    /// by finite differences on the output's times, all joints), rad^2/s^6. Zero for fewer than 4
    /// points.
    pub mean_squared_jerk: f64,
    /// The same on the path-point index instead of time (rad^2 per point^6): compares methods whose
    /// time parameterisations differ.
    pub mean_squared_jerk_per_point: f64,
}

/// The `similarity` block of the result document.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Similarity {
    /// Against the pre-processed human demonstration (`Outcome::human`).
    pub frechet: FrechetDistances,
    /// Achieved against the tracked reference (`Outcome::reference`).
    pub tracking: TrackingErrors,
    /// Achieved against the human (`Outcome::human`).
    pub human: HumanDeviation,
    pub smoothness: Smoothness,
}

fn check_finite3(what: &str, c: &[[f64; 3]]) -> Result<(), MetricsError> {
    if c.is_empty() {
        return Err(MetricsError::Empty { what: what.into() });
    }
    match c.iter().position(|p| p.iter().any(|v| !v.is_finite())) {
        Some(index) => Err(MetricsError::NonFinite {
            what: what.into(),
            index,
        }),
        None => Ok(()),
    }
}

fn quats(what: &str, c: &[[f64; 4]]) -> Result<Vec<UnitQuaternion<f64>>, MetricsError> {
    if c.is_empty() {
        return Err(MetricsError::Empty { what: what.into() });
    }
    c.iter()
        .enumerate()
        .map(|(index, q)| {
            let n = q.iter().map(|v| v * v).sum::<f64>();
            if q.iter().all(|v| v.is_finite()) && n > 1e-12 {
                Ok(quat_from_wxyz(*q))
            } else {
                Err(MetricsError::NonFinite {
                    what: what.into(),
                    index,
                })
            }
        })
        .collect()
}

fn diff(a: &[[f64; 3]], b: &[[f64; 3]]) -> Vec<[f64; 3]> {
    a.iter()
        .zip(b)
        .map(|(p, q)| [p[0] - q[0], p[1] - q[1], p[2] - q[2]])
        .collect()
}

fn relative(what: &str, a: &[[f64; 3]], b: &[[f64; 3]]) -> Result<Vec<[f64; 3]>, MetricsError> {
    if a.len() != b.len() {
        return Err(MetricsError::LengthMismatch {
            what: what.into(),
            a: a.len(),
            b: b.len(),
        });
    }
    Ok(diff(a, b))
}

fn frechet3(
    name: &str,
    h: &[[f64; 3]],
    r: &[[f64; 3]],
    normalise: bool,
    stop: &mut dyn FnMut() -> bool,
) -> Result<f64, MetricsError> {
    check_finite3(&format!("human.{name}"), h)?;
    check_finite3(&format!("achieved.{name}"), r)?;
    let d = if normalise {
        discrete_frechet_until(&normalise_minmax(h), &normalise_minmax(r), euclidean, stop)?
    } else {
        discrete_frechet_until(h, r, euclidean, stop)?
    };
    Ok(d.expect("checked non-empty"))
}

fn frechet_rot(
    name: &str,
    h: &[[f64; 4]],
    r: &[[f64; 4]],
    stop: &mut dyn FnMut() -> bool,
) -> Result<(f64, f64), MetricsError> {
    let hq = quats(&format!("human.{name}"), h)?;
    let rq = quats(&format!("achieved.{name}"), r)?;
    let geo = discrete_frechet_until(&hq, &rq, quat_angle, stop)?.expect("checked non-empty");
    let he: Vec<[f64; 3]> = hq.iter().map(euler_xyz).collect();
    let re: Vec<[f64; 3]> = rq.iter().map(euler_xyz).collect();
    let eul = discrete_frechet_until(&he, &re, euclidean, stop)?.expect("checked non-empty");
    Ok((geo, eul))
}

impl FrechetDistances {
    /// Fréchet distances between the human's trajectories and the robot's.
    pub fn compute(human: &ArmTrajectories, robot: &ArmTrajectories) -> Result<Self, MetricsError> {
        Self::compute_until(human, robot, &mut || false)
    }

    /// [`Self::compute`], asking `stop` before every row of every distance
    /// ([`discrete_frechet_until`]).
    pub fn compute_until(
        human: &ArmTrajectories,
        robot: &ArmTrajectories,
        stop: &mut dyn FnMut() -> bool,
    ) -> Result<Self, MetricsError> {
        let h_lrw = relative("human.lrw", &human.lw, &human.rw)?;
        let h_lew = relative("human.lew", &human.le, &human.lw)?;
        let h_rew = relative("human.rew", &human.re, &human.rw)?;
        let r_lrw = relative("achieved.lrw", &robot.lw, &robot.rw)?;
        let r_lew = relative("achieved.lew", &robot.le, &robot.lw)?;
        let r_rew = relative("achieved.rew", &robot.re, &robot.rw)?;
        let (lwo, lwo_euler) = frechet_rot("lwo", &human.lwo, &robot.lwo, stop)?;
        let (rwo, rwo_euler) = frechet_rot("rwo", &human.rwo, &robot.rwo, stop)?;
        Ok(FrechetDistances {
            lw: frechet3("lw", &human.lw, &robot.lw, true, stop)?,
            rw: frechet3("rw", &human.rw, &robot.rw, true, stop)?,
            le: frechet3("le", &human.le, &robot.le, true, stop)?,
            re: frechet3("re", &human.re, &robot.re, true, stop)?,
            lrw: frechet3("lrw", &h_lrw, &r_lrw, false, stop)?,
            lew: frechet3("lew", &h_lew, &r_lew, false, stop)?,
            rew: frechet3("rew", &h_rew, &r_rew, false, stop)?,
            lwo,
            rwo,
            lwo_euler,
            rwo_euler,
        })
    }
}

/// Mean and max of point-wise distances, pooled over several curve pairs of equal lengths.
fn pooled(what: &str, pairs: &[(&[[f64; 3]], &[[f64; 3]])]) -> Result<(f64, f64), MetricsError> {
    let mut sum = 0.0;
    let mut max: f64 = 0.0;
    let mut n = 0usize;
    for (a, b) in pairs {
        if a.len() != b.len() {
            return Err(MetricsError::LengthMismatch {
                what: what.into(),
                a: a.len(),
                b: b.len(),
            });
        }
        check_finite3(what, a)?;
        check_finite3(what, b)?;
        for (p, q) in a.iter().zip(b.iter()) {
            let d = euclidean(p, q);
            sum += d;
            max = max.max(d);
            n += 1;
        }
    }
    Ok((sum / n as f64, max))
}

impl HumanDeviation {
    /// Point-wise deviation of what the robot did from the human's demonstration.
    pub fn compute(
        achieved: &ArmTrajectories,
        human: &ArmTrajectories,
    ) -> Result<Self, MetricsError> {
        let wrist = TrackingErrors::compute(achieved, human)?;
        let mut sum = 0.0;
        let mut max: f64 = 0.0;
        let mut n = 0usize;
        for (name, (aw, ae), (hw, he)) in [
            ("left", (&achieved.lw, &achieved.le), (&human.lw, &human.le)),
            (
                "right",
                (&achieved.rw, &achieved.re),
                (&human.rw, &human.re),
            ),
        ] {
            // Achieved and human have equal lengths (checked by `TrackingErrors::compute`); a
            // document whose elbows and wrists differ in number is compared on the points both have.
            for k in 0..aw.len().min(ae.len()) {
                let d = |w: &[f64; 3], e: &[f64; 3]| {
                    Vector3::new(e[0] - w[0], e[1] - w[1], e[2] - w[2])
                };
                let (a, h) = (d(&aw[k], &ae[k]), d(&hw[k], &he[k]));
                let angle = a.angle(&h);
                if !angle.is_finite() {
                    return Err(MetricsError::NonFinite {
                        what: format!("{name} wrist-to-elbow direction"),
                        index: k,
                    });
                }
                sum += angle;
                max = max.max(angle);
                n += 1;
            }
        }
        Ok(HumanDeviation {
            wrist_position_mean: wrist.wrist_position_mean,
            wrist_position_max: wrist.wrist_position_max,
            wrist_angle_mean: wrist.wrist_angle_mean,
            wrist_angle_max: wrist.wrist_angle_max,
            elbow_direction_mean: sum / n.max(1) as f64,
            elbow_direction_max: max,
        })
    }
}

impl TrackingErrors {
    /// Point-wise errors between what the robot did and the reference it tracked.
    pub fn compute(
        achieved: &ArmTrajectories,
        reference: &ArmTrajectories,
    ) -> Result<Self, MetricsError> {
        let (wrist_position_mean, wrist_position_max) = pooled(
            "wrist position",
            &[(&achieved.lw, &reference.lw), (&achieved.rw, &reference.rw)],
        )?;
        let (elbow_mean, elbow_max) = pooled(
            "elbow position",
            &[(&achieved.le, &reference.le), (&achieved.re, &reference.re)],
        )?;
        let mut sum = 0.0;
        let mut max: f64 = 0.0;
        let mut n = 0usize;
        for (name, a, b) in [
            ("lwo", &achieved.lwo, &reference.lwo),
            ("rwo", &achieved.rwo, &reference.rwo),
        ] {
            if a.len() != b.len() {
                return Err(MetricsError::LengthMismatch {
                    what: name.into(),
                    a: a.len(),
                    b: b.len(),
                });
            }
            let qa = quats(&format!("achieved.{name}"), a)?;
            let qb = quats(&format!("reference.{name}"), b)?;
            for (p, q) in qa.iter().zip(&qb) {
                let d = quat_angle(p, q);
                sum += d;
                max = max.max(d);
                n += 1;
            }
        }
        Ok(TrackingErrors {
            wrist_position_mean,
            wrist_position_max,
            wrist_angle_mean: sum / n as f64,
            wrist_angle_max: max,
            elbow_mean,
            elbow_max,
        })
    }
}

/// Mean over interior samples of the squared norm of the third derivative of `positions` (one row
/// per sample) with respect to `times`, by repeated first differences on the midpoints of the
/// previous level (exact for cubics on any grid spacing up to the midpoint approximation).
fn mean_squared_jerk(times: &[f64], positions: &[Vec<f64>]) -> f64 {
    let n = positions.len().min(times.len());
    if n < 4 {
        return 0.0;
    }
    let mut t: Vec<f64> = times[..n].to_vec();
    let mut level: Vec<Vec<f64>> = positions[..n].to_vec();
    for _ in 0..3 {
        let mut next = Vec::with_capacity(level.len() - 1);
        let mut tn = Vec::with_capacity(level.len() - 1);
        for i in 0..level.len() - 1 {
            let dt = t[i + 1] - t[i];
            let dt = if dt.abs() > 1e-12 { dt } else { 1e-12 };
            next.push(
                level[i + 1]
                    .iter()
                    .zip(&level[i])
                    .map(|(b, a)| (b - a) / dt)
                    .collect::<Vec<f64>>(),
            );
            tn.push(0.5 * (t[i] + t[i + 1]));
        }
        level = next;
        t = tn;
    }
    level
        .iter()
        .map(|j| j.iter().map(|v| v * v).sum::<f64>())
        .sum::<f64>()
        / level.len() as f64
}

impl Smoothness {
    pub fn compute(times: &[f64], positions: &[Vec<f64>]) -> Self {
        let index: Vec<f64> = (0..positions.len()).map(|i| i as f64).collect();
        Smoothness {
            mean_squared_jerk: mean_squared_jerk(times, positions),
            mean_squared_jerk_per_point: mean_squared_jerk(&index, positions),
        }
    }
}

impl Similarity {
    /// All metrics of one result: `human` is the pre-processed demonstration, `achieved` what the
    /// robot does, `reference` what it was asked to track; `times` and `positions` the joint
    /// trajectory.
    pub fn compute(
        human: &ArmTrajectories,
        achieved: &ArmTrajectories,
        reference: &ArmTrajectories,
        times: &[f64],
        positions: &[Vec<f64>],
    ) -> Result<Self, MetricsError> {
        Self::compute_until(human, achieved, reference, times, positions, &mut || false)
    }

    /// [`Self::compute`], asking `stop` before every row of the Fréchet distances (the O(n^2)
    /// part; the rest is linear): [`MetricsError::Stopped`] when it said stop.
    pub fn compute_until(
        human: &ArmTrajectories,
        achieved: &ArmTrajectories,
        reference: &ArmTrajectories,
        times: &[f64],
        positions: &[Vec<f64>],
        stop: &mut dyn FnMut() -> bool,
    ) -> Result<Self, MetricsError> {
        Ok(Similarity {
            frechet: FrechetDistances::compute_until(human, achieved, stop)?,
            tracking: TrackingErrors::compute(achieved, reference)?,
            human: HumanDeviation::compute(achieved, human)?,
            smoothness: Smoothness::compute(times, positions),
        })
    }
}

impl Similarity {
    /// The metrics of a result document: its `human`, `achieved` and `reference` trajectories and its
    /// joint trajectory.
    pub fn of_outcome(o: &crate::retarget::Outcome) -> Result<Self, MetricsError> {
        Self::of_outcome_until(o, &mut || false)
    }

    /// [`Self::of_outcome`], asking `stop` ([`Self::compute_until`]).
    pub fn of_outcome_until(
        o: &crate::retarget::Outcome,
        stop: &mut dyn FnMut() -> bool,
    ) -> Result<Self, MetricsError> {
        Similarity::compute_until(
            &o.human,
            &o.achieved,
            &o.reference,
            &o.times,
            &o.positions,
            stop,
        )
    }
}

/// Helper for callers holding nalgebra vectors.
pub fn to_array(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jerk_of_a_cubic_is_its_constant_third_derivative() {
        // q(t) = t^3 on a non-uniform grid: third derivative 6 everywhere.
        let times = [0.0, 0.1, 0.25, 0.3, 0.5, 0.7, 0.75, 1.0];
        let pos: Vec<Vec<f64>> = times.iter().map(|t: &f64| vec![t.powi(3)]).collect();
        let s = mean_squared_jerk(&times, &pos);
        // Midpoint differencing is exact for the cubic's third derivative only on uniform grids;
        // on this grid it stays within 10 per cent.
        assert!((s.sqrt() - 6.0).abs() < 0.6, "{s}");
        let uniform: Vec<f64> = (0..8).map(|i| i as f64 * 0.1).collect();
        let pos: Vec<Vec<f64>> = uniform
            .iter()
            .map(|t| vec![t.powi(3), 2.0 * t * t])
            .collect();
        assert!((mean_squared_jerk(&uniform, &pos) - 36.0).abs() < 1e-6);
    }
}
