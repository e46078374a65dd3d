//! Time parameterisation of a joint path: keep the demonstration's rhythm, respect the velocity limits.
//!
//! The path points come with the demonstration's (resampled) times. Each segment keeps its duration
//! unless some joint would exceed `fraction * velocity_limit` on it with linear interpolation; then
//! only that segment is stretched to the shortest duration that respects every joint's limit. So the
//! parts of the sign the robot can follow keep the human's timing exactly, and slow parts are not
//! sped up. (A uniform slow-down would keep relative timing too, but would slow the whole sign for
//! one fast instant.)

/// New times for `positions` (point-major, `dim` values per point) given the demonstration's
/// `times`, the joints' `velocity_limits` (rad/s) and the usable `fraction` of them (0, 1].
/// The first time is kept; the result is strictly increasing when `times` is.
pub fn respect_velocity_limits(
    times: &[f64],
    positions: &[f64],
    dim: usize,
    velocity_limits: &[f64],
    fraction: f64,
) -> Vec<f64> {
    let n = times.len();
    assert_eq!(positions.len(), n * dim, "positions do not match times");
    assert_eq!(velocity_limits.len(), dim, "one velocity limit per joint");
    let mut out = Vec::with_capacity(n);
    if n == 0 {
        return out;
    }
    out.push(times[0]);
    for k in 1..n {
        let dt = times[k] - times[k - 1];
        let mut need = 0.0f64;
        for j in 0..dim {
            let v = velocity_limits[j] * fraction;
            if v > 0.0 && v.is_finite() {
                need = need.max((positions[k * dim + j] - positions[(k - 1) * dim + j]).abs() / v);
            }
        }
        out.push(out[k - 1] + dt.max(need));
    }
    out
}

/// Largest ratio of joint speed to its limit over the segments (<= 1 means within the limits).
pub fn velocity_ratio(
    times: &[f64],
    positions: &[f64],
    dim: usize,
    velocity_limits: &[f64],
) -> f64 {
    let mut worst = 0.0f64;
    for k in 1..times.len() {
        let dt = times[k] - times[k - 1];
        for j in 0..dim {
            let dq = (positions[k * dim + j] - positions[(k - 1) * dim + j]).abs();
            if dq == 0.0 {
                continue;
            }
            let r = if dt > 0.0 {
                dq / dt / velocity_limits[j]
            } else {
                f64::INFINITY
            };
            worst = worst.max(r);
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_too_fast_segments_are_stretched() {
        let times = [0.0, 0.1, 0.2, 0.3];
        // Joint 0 moves 0.05 rad per segment except 1.0 rad on the second; limit 2 rad/s.
        let pos = [0.0, 0.0, 0.05, 0.0, 1.05, 0.0, 1.10, 0.0];
        let t = respect_velocity_limits(&times, &pos, 2, &[2.0, 1.0], 1.0);
        assert!((t[1] - 0.1).abs() < 1e-12);
        assert!((t[2] - t[1] - 0.5).abs() < 1e-12, "{t:?}");
        assert!((t[3] - t[2] - 0.1).abs() < 1e-12);
        assert!(velocity_ratio(&t, &pos, 2, &[2.0, 1.0]) <= 1.0 + 1e-12);
        assert!(velocity_ratio(&times, &pos, 2, &[2.0, 1.0]) > 1.0);
    }
}
