//! Retarget the shared sample inputs and judge each result twice: by the run's own verdict (the
//! built-in robot's meshes) and on the reference robot of `shared/reference` (the authors' URDF,
//! YuMi's collision meshes as that URDF names them, the Inspire hands' own meshes, the authors' SRDF pairs).
//!
//!     cargo run --release -p signmotion-core --example mesh_report -- ../shared [method]

use signmotion_core::demo::mocap::{import_csv, MocapOptions};
use signmotion_core::pose::{import_pose, PoseImportOptions};
use signmotion_core::retarget::{retarget, Method, NoObserver, Options};
use signmotion_core::robot::{PackagePaths, Robot};
use std::path::{Path, PathBuf};

fn reference_robot(shared: &Path) -> Robot {
    let r = shared.join("reference");
    let urdf = std::fs::read_to_string(r.join("yumi_with_inspire_hands.urdf")).unwrap();
    let srdf = std::fs::read_to_string(r.join("yumi_with_inspire_hands.srdf")).unwrap();
    let mut cfg = include_str!("../../../assets/robots/yumi-inspire/robot.toml").to_string();
    for (side, p) in [("left", "link"), ("right", "Link")] {
        let c = format!("couplings = [{{ joint = \"{p}11\", follows = \"{p}1\", multiplier = 1.06 }}, {{ joint = \"{p}22\", follows = \"{p}2\", multiplier = 1.06 }}, {{ joint = \"{p}33\", follows = \"{p}3\", multiplier = 1.06 }}, {{ joint = \"{p}44\", follows = \"{p}4\", multiplier = 1.06 }}, {{ joint = \"{p}52\", follows = \"{p}51\", multiplier = -1.0 }}, {{ joint = \"{p}53\", follows = \"{p}51\", multiplier = -1.1 }}]\n");
        let key = format!("[hands.{side}]\n");
        let i = cfg.find(&key).unwrap() + key.len();
        cfg.insert_str(i, &c);
    }
    let src = PackagePaths {
        roots: vec![r.join("meshes")],
        ..Default::default()
    };
    Robot::load("reference", &urdf, &cfg, Some(&srdf), &src).unwrap()
}

fn main() {
    let shared = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "../shared".into()),
    );
    let method: Method = std::env::args()
        .nth(2)
        .map(|m| serde_json::from_value(serde_json::Value::String(m)).unwrap())
        .unwrap_or(Method::Dmp);
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let reference = reference_robot(&shared);
    let mut inputs = Vec::new();
    for m in ["circle", "pull", "push", "sweep"] {
        let p = shared.join(format!("data/mocap/left_arm_{m}_motion.csv"));
        let text = std::fs::read_to_string(&p).unwrap();
        let d = import_csv(
            &text,
            &MocapOptions {
                mirror: true,
                ..Default::default()
            },
        )
        .unwrap()
        .demo;
        inputs.push((format!("{m} (mirrored)"), d));
    }
    for p in ["sign_example_97f.pose", "sign_7bd6dd_91f.pose"] {
        let bytes = std::fs::read(shared.join("data/pose").join(p)).unwrap();
        inputs.push((
            p.to_string(),
            import_pose(&bytes, &PoseImportOptions::default()).unwrap(),
        ));
    }
    let names = reference.link_names();
    for (label, demo) in inputs {
        let opts = Options {
            method,
            ..Options::default()
        };
        let t = std::time::Instant::now();
        let o = retarget(&robot, &demo, &opts, &mut NoObserver).unwrap();
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let flat: Vec<f64> = o.positions.iter().flatten().copied().collect();
        let c = reference.check_path(&flat, 0.005);
        let f = &o.feasibility;
        println!(
            "{label:28} {:?} rounds {} {ms:6.0} ms | own: collide {} segs, clearance {:.1} mm ({} - {}), {} configs | reference: collide {} segs{}",
            o.status,
            o.rounds_used,
            f.colliding_segments,
            f.min_distance * 1e3,
            f.min_distance_pair[0],
            f.min_distance_pair[1],
            f.checked_configurations,
            c.colliding_segments,
            c.first_collision
                .map(|x| format!(", first {} - {} at segment {}", names[x.pair.0], names[x.pair.1], x.segment))
                .unwrap_or_default()
        );
    }
}
