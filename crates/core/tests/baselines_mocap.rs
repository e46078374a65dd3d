//! Every baseline on the shared mocap demonstrations (made two-armed by mirroring the left arm
//! through the sagittal plane, y -> -y).

mod common;

use std::path::PathBuf;

use nalgebra::Vector3;
use signmotion_core::baselines::{self, BaselineInput};
use signmotion_core::demo::shoulder::{estimate_shoulder, SphereFitOptions};
use signmotion_core::demo::Side;
use signmotion_core::math::{quat_from_wxyz, quat_to_wxyz};
use signmotion_core::retarget::{ArmTrajectories, Method};
use signmotion_core::robot::Robot;

fn shared() -> Option<PathBuf> {
    common::shared_with("data/mocap")
}

/// Input of the baselines straight from the imported frames (robot base frame, every k-th frame),
/// without the hand-length correction.
fn input(robot: &Robot, path: &std::path::Path, points: usize) -> BaselineInput {
    let demo = common::mirrored_mocap(path);
    let n = demo.frames.len();
    let idx: Vec<usize> = (0..points).map(|k| k * (n - 1) / (points - 1)).collect();
    let mut raw = ArmTrajectories::default();
    let mut reference = ArmTrajectories::default();
    let mut shoulders = [Vector3::zeros(); 2];
    for (s, side) in Side::BOTH.into_iter().enumerate() {
        let v = |a: [f64; 3]| Vector3::new(a[0], a[1], a[2]);
        let el: Vec<_> = demo.frames.iter().map(|f| v(f.arm(side).elbow)).collect();
        let wr: Vec<_> = demo.frames.iter().map(|f| v(f.arm(side).wrist)).collect();
        shoulders[s] = estimate_shoulder(&el, &wr, None, &SphereFitOptions::default()).centre;
        let off = robot.hand_frame_offset(side);
        for &k in &idx {
            let a = demo.frames[k].arm(side);
            let link = quat_to_wxyz(&(quat_from_wxyz(a.wrist_quat) * off));
            let (rw, ro, re, lw, lo, le) = match side {
                Side::Left => (
                    &mut raw.lw,
                    &mut raw.lwo,
                    &mut raw.le,
                    &mut reference.lw,
                    &mut reference.lwo,
                    &mut reference.le,
                ),
                Side::Right => (
                    &mut raw.rw,
                    &mut raw.rwo,
                    &mut raw.re,
                    &mut reference.rw,
                    &mut reference.rwo,
                    &mut reference.re,
                ),
            };
            rw.push(a.wrist);
            ro.push(a.wrist_quat);
            re.push(a.elbow);
            lw.push(a.wrist);
            lo.push(link);
            le.push(a.elbow);
        }
    }
    BaselineInput {
        reference,
        raw,
        shoulders,
    }
}

#[test]
fn every_baseline_runs_on_every_mocap_file() {
    let Some(shared) = shared() else { return };
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let mut files: Vec<_> = std::fs::read_dir(shared.join("data/mocap"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "csv"))
        .collect();
    files.sort();
    for f in &files {
        let inp = input(&robot, f, 50);
        for m in [Method::PureIk, Method::PositionScaling, Method::Affine] {
            let t0 = std::time::Instant::now();
            let out = baselines::solve(&robot, m, &inp, None).unwrap();
            let ms = t0.elapsed().as_secs_f64() * 1e3;
            assert_eq!(out.positions.len(), 50);
            let mut st = robot.new_state();
            let mut min_d = f64::INFINITY;
            for row in &out.positions {
                assert_eq!(row.len(), robot.dof());
                assert!(
                    row.iter().all(|v| v.is_finite()),
                    "{m:?}: non-finite joint value"
                );
                if m != Method::Affine {
                    // The IK clamps to the limits; affine only penalises leaving them.
                    for (i, v) in row.iter().enumerate() {
                        assert!(
                            *v >= robot.lower()[i] - 1e-12 && *v <= robot.upper()[i] + 1e-12,
                            "{m:?}: joint {i} = {v}"
                        );
                    }
                }
            }
            for w in out.positions.windows(2) {
                let c = robot.check_segment(&w[0], &w[1], &mut st, 1e-3);
                min_d = min_d.min(c.min_distance);
            }
            let ach = baselines::achieved(&robot, &out.positions);
            let err = ach
                .lw
                .iter()
                .zip(&inp.reference.lw)
                .map(|(a, b)| {
                    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
                })
                .fold(0.0, f64::max);
            eprintln!(
                "{} {:?}: {:.0} ms, min distance {:.4}, worst lw {:.4}; {}",
                f.file_name().unwrap().to_string_lossy(),
                m,
                ms,
                min_d,
                err,
                out.termination
            );
        }
    }
}
