//! Gap filling and smoothing of landmark tracks.
//!
//! - [`fill_short_gaps`]: a run of missing samples no longer than `max_gap` frames is filled by
//!   interpolation between the samples on either side (linear for points, geodesic for rotations);
//!   a short run at the start or end of the clip holds the nearest sample. Longer runs stay missing
//!   and are returned, so the caller can apply its policy (error, bridge, or another source).
//! - [`bridge`]: fills every remaining run, interior ones by interpolation, the ends by holding.
//! - [`savitzky_golay`]: zero-phase local least-squares polynomial smoothing (the Savitzky–Golay
//!   filter). Offline import has the whole clip, so a non-causal filter without lag is preferable to
//!   a causal One-Euro filter. Near the clip's ends the window is shifted to stay inside the clip
//!   and the local polynomial is evaluated off-centre (the usual "interp" edge mode), so the ends
//!   are neither padded nor lagged.

use nalgebra::{DMatrix, Matrix3, Vector3};

/// A run of missing samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Gap {
    /// First missing frame.
    pub start: usize,
    /// Number of missing frames.
    pub len: usize,
}

/// Fill the runs of `None` no longer than `max_gap`; return the longer runs, left as `None`.
/// `lerp(a, b, u)` interpolates from `a` (u = 0) to `b` (u = 1). A track with no sample at all is
/// returned unchanged as one long gap.
pub fn fill_short_gaps<T: Clone>(
    track: &mut [Option<T>],
    max_gap: usize,
    lerp: impl Fn(&T, &T, f64) -> T,
) -> Vec<Gap> {
    let mut long = Vec::new();
    for gap in gaps(track) {
        if gap.len > max_gap || gap.len == track.len() {
            long.push(gap);
        } else {
            fill(track, gap, &lerp);
        }
    }
    long
}

/// Fill every run of `None`: interior runs by interpolation, runs at the ends by holding the nearest
/// sample. A track with no sample at all stays empty.
pub fn bridge<T: Clone>(track: &mut [Option<T>], lerp: impl Fn(&T, &T, f64) -> T) {
    for gap in gaps(track) {
        if gap.len < track.len() {
            fill(track, gap, &lerp);
        }
    }
}

/// The runs of `None` in a track.
pub fn gaps<T>(track: &[Option<T>]) -> Vec<Gap> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < track.len() {
        if track[i].is_none() {
            let start = i;
            while i < track.len() && track[i].is_none() {
                i += 1;
            }
            out.push(Gap {
                start,
                len: i - start,
            });
        } else {
            i += 1;
        }
    }
    out
}

fn fill<T: Clone>(track: &mut [Option<T>], gap: Gap, lerp: &impl Fn(&T, &T, f64) -> T) {
    let before = gap.start.checked_sub(1).and_then(|i| track[i].clone());
    let after = track.get(gap.start + gap.len).cloned().flatten();
    for k in 0..gap.len {
        track[gap.start + k] = match (&before, &after) {
            (Some(a), Some(b)) => Some(lerp(a, b, (k + 1) as f64 / (gap.len + 1) as f64)),
            (Some(a), None) => Some(a.clone()),
            (None, Some(b)) => Some(b.clone()),
            (None, None) => None,
        };
    }
}

/// Savitzky–Golay smoothing parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SavitzkyGolay {
    /// Half window in frames: each output fits `2 * half_window + 1` samples.
    pub half_window: usize,
    /// Degree of the local polynomial.
    pub degree: usize,
}

impl SavitzkyGolay {
    /// The filter's weights: `weights[p][j]` is the weight of window sample `j` for an output at
    /// window position `p` (p = half_window in the interior; other positions near the clip's ends).
    /// Returns the window length used (shortened for clips shorter than the window).
    fn weights(&self, n: usize) -> (usize, Vec<Vec<f64>>) {
        let win = (2 * self.half_window + 1).min(n);
        let degree = self.degree.min(win.saturating_sub(1));
        let scale = (win.max(2) - 1) as f64;
        let mut weights = Vec::with_capacity(win);
        for p in 0..win {
            // Design matrix of the polynomial in the scaled offset (j - p) / scale.
            let a = DMatrix::from_fn(win, degree + 1, |j, k| {
                ((j as f64 - p as f64) / scale).powi(k as i32)
            });
            let ata = a.transpose() * &a;
            let inv = ata
                .try_inverse()
                .expect("Vandermonde normal matrix of distinct nodes is invertible");
            // Value at offset 0 = first coefficient = e0^T (A^T A)^-1 A^T.
            let row = inv.row(0) * a.transpose();
            weights.push(row.iter().copied().collect());
        }
        (win, weights)
    }

    /// Smooth one scalar channel.
    pub fn smooth(&self, x: &[f64]) -> Vec<f64> {
        let n = x.len();
        if n < 3 || self.half_window == 0 {
            return x.to_vec();
        }
        let (win, w) = self.weights(n);
        let half = win / 2;
        (0..n)
            .map(|i| {
                let lo = i.saturating_sub(half).min(n - win);
                let p = i - lo;
                w[p].iter().zip(&x[lo..lo + win]).map(|(a, b)| a * b).sum()
            })
            .collect()
    }

    /// Smooth a track of points, coordinate by coordinate.
    pub fn smooth_points(&self, x: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
        let chans: Vec<Vec<f64>> = (0..3)
            .map(|k| self.smooth(&x.iter().map(|v| v[k]).collect::<Vec<_>>()))
            .collect();
        (0..x.len())
            .map(|i| Vector3::new(chans[0][i], chans[1][i], chans[2][i]))
            .collect()
    }

    /// Smooth a track of rotations: element-wise on the matrices, then projected back onto SO(3)
    /// (no quaternion sign ambiguity; accurate while the rotation changes little within a window).
    pub fn smooth_rotations(&self, r: &[Matrix3<f64>]) -> Vec<Matrix3<f64>> {
        let mut chans = Vec::with_capacity(9);
        for k in 0..9 {
            chans.push(self.smooth(&r.iter().map(|m| m[k]).collect::<Vec<_>>()));
        }
        (0..r.len())
            .map(|i| crate::math::project_so3(&Matrix3::from_fn(|a, b| chans[a + 3 * b][i])))
            .collect()
    }

    /// Smooth a track of vectors of fixed length `N`.
    pub fn smooth_arrays<const N: usize>(&self, x: &[[f64; N]]) -> Vec<[f64; N]> {
        let chans: Vec<Vec<f64>> = (0..N)
            .map(|k| self.smooth(&x.iter().map(|v| v[k]).collect::<Vec<_>>()))
            .collect();
        (0..x.len())
            .map(|i| std::array::from_fn(|k| chans[k][i]))
            .collect()
    }
}

/// Linear interpolation of points.
pub fn lerp_point(a: &Vector3<f64>, b: &Vector3<f64>, u: f64) -> Vector3<f64> {
    a + (b - a) * u
}

/// Geodesic interpolation of rotations.
pub fn lerp_rotation(a: &Matrix3<f64>, b: &Matrix3<f64>, u: f64) -> Matrix3<f64> {
    crate::math::slerp_so3(a, b, u)
}

/// Linear interpolation of arrays.
pub fn lerp_array<const N: usize>(a: &[f64; N], b: &[f64; N], u: f64) -> [f64; N] {
    std::array::from_fn(|k| a[k] + (b[k] - a[k]) * u)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_gaps_are_interpolated_and_long_ones_returned() {
        let mut t: Vec<Option<f64>> = vec![
            Some(0.0),
            None,
            None,
            Some(3.0),
            None,
            None,
            None,
            None,
            Some(8.0),
            None,
        ];
        let long = fill_short_gaps(&mut t, 2, |a, b, u| a + (b - a) * u);
        assert_eq!(&t[..4], &[Some(0.0), Some(1.0), Some(2.0), Some(3.0)]);
        assert_eq!(long, vec![Gap { start: 4, len: 4 }]);
        assert_eq!(
            t[9],
            Some(8.0),
            "a short trailing gap holds the last sample"
        );
        bridge(&mut t, |a, b, u| a + (b - a) * u);
        assert_eq!(&t[4..8], &[Some(4.0), Some(5.0), Some(6.0), Some(7.0)]);
    }

    #[test]
    fn an_empty_track_stays_empty() {
        let mut t: Vec<Option<f64>> = vec![None; 3];
        assert_eq!(
            fill_short_gaps(&mut t, 10, |a, _, _| *a),
            vec![Gap { start: 0, len: 3 }]
        );
        bridge(&mut t, |a, _, _| *a);
        assert!(t.iter().all(Option::is_none));
    }

    #[test]
    fn savitzky_golay_preserves_polynomials_up_to_its_degree() {
        let sg = SavitzkyGolay {
            half_window: 4,
            degree: 2,
        };
        let x: Vec<f64> = (0..20)
            .map(|i| 0.5 + 0.1 * i as f64 - 0.02 * (i * i) as f64)
            .collect();
        let y = sg.smooth(&x);
        for (a, b) in x.iter().zip(&y) {
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
    }

    #[test]
    fn savitzky_golay_reduces_noise() {
        let sg = SavitzkyGolay {
            half_window: 4,
            degree: 2,
        };
        // Deterministic "noise": alternating +-1 on a constant.
        let x: Vec<f64> = (0..50)
            .map(|i| if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let y = sg.smooth(&x);
        let rms = (y[5..45].iter().map(|v| v * v).sum::<f64>() / 40.0).sqrt();
        assert!(rms < 0.2, "rms {rms}");
    }

    #[test]
    fn short_clips_are_handled() {
        let sg = SavitzkyGolay {
            half_window: 5,
            degree: 2,
        };
        assert_eq!(sg.smooth(&[1.0, 2.0]), vec![1.0, 2.0]);
        let y = sg.smooth(&[1.0, 2.0, 3.0, 4.0]);
        for (a, b) in y.iter().zip([1.0, 2.0, 3.0, 4.0]) {
            assert!((a - b).abs() < 1e-9);
        }
    }
}
