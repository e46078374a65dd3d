//! The DMP pipeline on the shared mocap recordings: import (mirrored), validate, pre-process to 50
//! path points, learn the four leader-follower DMPs, reproduce with the original starts and goals.

mod common;

use nalgebra::{Rotation3, Vector3};
use signmotion_core::demo::validate::{validate, ValidationLimits};
use signmotion_core::demo::Placement;
use signmotion_core::dmp::{DmpConfig, LeaderFollower};
use signmotion_core::preprocess::{preprocess, RobotHand};

fn shared_dir() -> Option<std::path::PathBuf> {
    common::shared_with("data/mocap")
}

fn max_err(a: &[Vector3<f64>], b: &[Vector3<f64>]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).norm())
        .fold(0.0, f64::max)
}

/// Reproduction error of the four superposed trajectories (LW, RW, LE, RE) with the original starts
/// and goals, at the 50 path points: below 1 mm for every recording (max over points and
/// trajectories; measured at most 0.38 mm, figures printed).
#[test]
fn dmps_reproduce_every_mocap_recording() {
    let Some(dir) = shared_dir() else { return };
    let yumi = RobotHand {
        hand_length: 0.2,
        pointing_axis: Vector3::z(),
        fixed_rotation: Rotation3::from_axis_angle(&Vector3::y_axis(), std::f64::consts::FRAC_PI_2)
            .into_inner(),
    };
    let mut files: Vec<_> = std::fs::read_dir(dir.join("data/mocap"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "csv"))
        .collect();
    files.sort();
    for f in files {
        let demo = validate(&common::mirrored_mocap(&f), &ValidationLimits::default()).unwrap();
        let origin = Placement {
            translation: [0.0; 3],
            rotation: None,
        };
        let p = preprocess(&demo, None, &origin, 50, &[yumi.clone(), yumi.clone()]).unwrap();
        let t: Vec<f64> = p.times.iter().map(|s| s - p.times[0]).collect();
        let human = p.points();
        let lf = LeaderFollower::learn(&t, &human, &DmpConfig::default()).unwrap();
        let rep = LeaderFollower::reproduce(&lf.rollout_basis(&t), &lf.demo_starts_goals());
        let e = [
            max_err(&rep.lw, &human.lw),
            max_err(&rep.rw, &human.rw),
            max_err(&rep.le, &human.le),
            max_err(&rep.re, &human.re),
        ];
        let rms = (human
            .lw
            .iter()
            .zip(&rep.lw)
            .map(|(a, b)| (a - b).norm_squared())
            .sum::<f64>()
            / 50.0)
            .sqrt();
        println!(
            "{}: max error LW {:.2} RW {:.2} LE {:.2} RE {:.2} mm, LW rms {:.2} mm",
            f.file_name().unwrap().to_string_lossy(),
            e[0] * 1e3,
            e[1] * 1e3,
            e[2] * 1e3,
            e[3] * 1e3,
            rms * 1e3
        );
        assert!(e.iter().all(|&v| v < 1e-3), "{e:?}");
    }
}
