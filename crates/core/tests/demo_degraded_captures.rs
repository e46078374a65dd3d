//! Real captures are imperfect: estimates that are ill conditioned give warnings and documented
//! defaults, not refusals; data that is really broken is still refused, with the frame and line.
//!
//! The captures here are made by the test: a two-armed mocap CSV (wrist position, hand rigid-body
//! rotation, elbow) in the robot's base frame, with arms moving in front of the robot. Its right
//! hand's marker body slips half-way (it turns by 160 degrees about the hand's z axis, so the
//! forearm direction in the body frame is not constant and the hand-frame offset cannot be
//! estimated), and its left elbow barely moves (the shoulder's sphere fit is degenerate).

use nalgebra::{Matrix3, Rotation3, Vector3};
use signmotion_core::demo::mocap::{import_csv, MocapOptions};
use signmotion_core::demo::validate::ValidationLimits;
use signmotion_core::demo::WarningCode;
use signmotion_core::retarget::{retarget, NoObserver, Options, Status};
use signmotion_core::robot::Robot;

const FRAMES: usize = 90;
const FOREARM: f64 = 0.22;

/// The canonical hand frame of a hand whose fingers continue the forearm `x` (z as near +z of
/// the data frame as x allows).
fn hand_frame(x: Vector3<f64>) -> Matrix3<f64> {
    let x = x.normalize();
    let z = (Vector3::z() - x * x.z).normalize();
    let y = z.cross(&x);
    Matrix3::from_columns(&[x, y, z])
}

/// One arm per frame: (wrist, body rotation, elbow).
type Arm = Vec<(Vector3<f64>, Matrix3<f64>, Vector3<f64>)>;

/// The left arm: an elbow that wobbles by a millimetre about a fixed point, the forearm swinging
/// forward and up; the marker body is turned from the hand by a fixed rotation.
fn left_arm() -> Arm {
    let offset = Rotation3::from_euler_angles(0.3, -0.5, 1.2).into_inner();
    (0..FRAMES)
        .map(|k| {
            let u = k as f64 / (FRAMES - 1) as f64;
            let a = 0.9 * (std::f64::consts::PI * u).sin();
            let elbow = Vector3::new(0.09, 0.27, 0.31)
                + 0.001 * Vector3::new(u.sin(), (3.0 * u).cos(), 0.0);
            let dir = Vector3::new(a.cos(), -0.25, -0.4 + a.sin());
            let wrist = elbow + FOREARM * dir.normalize();
            (wrist, hand_frame(dir) * offset.transpose(), elbow)
        })
        .collect()
}

/// The right arm: the elbow on a sphere about a shoulder, the forearm moving; the marker body is
/// the hand's axes until frame `slip`, then turned by 160 degrees about the hand's z axis.
fn right_arm(slip: usize) -> Arm {
    let shoulder = Vector3::new(0.0, -0.27, 0.47);
    let turned = Rotation3::from_axis_angle(&Vector3::z_axis(), 160f64.to_radians()).into_inner();
    (0..FRAMES)
        .map(|k| {
            let u = k as f64 / (FRAMES - 1) as f64;
            // Flexion and abduction both sweep (a patch of the sphere, not a curve).
            let th = 0.7 * (std::f64::consts::TAU * u).sin();
            let ph = 0.2 + 0.5 * (1.5 * std::f64::consts::PI * u).sin().powi(2);
            let (p, q) = (th, ph - 0.2);
            let upper = Vector3::new(th.sin(), -ph.sin(), -th.cos() * ph.cos());
            let elbow = shoulder + 0.17 * upper;
            let dir = Vector3::new(1.0, 0.15 + 0.3 * q, 0.6 * p.cos() - 0.1);
            let wrist = elbow + FOREARM * dir.normalize();
            let hand = hand_frame(dir);
            (wrist, if k < slip { hand } else { hand * turned }, elbow)
        })
        .collect()
}

fn csv(left: &Arm, right: &Arm) -> String {
    let mut header = vec!["frame".to_string()];
    for p in ["l", "r"] {
        for c in ["x", "y", "z"] {
            header.push(format!("{p}_wrist_{c}"));
        }
        for i in 0..3 {
            for j in 0..3 {
                header.push(format!("{p}_wrist_R{i}{j}"));
            }
        }
        for c in ["x", "y", "z"] {
            header.push(format!("{p}_elbow_{c}"));
        }
    }
    let mut out = header.join(",") + "\n";
    for k in 0..FRAMES {
        let mut row = vec![k.to_string()];
        for arm in [left, right] {
            let (w, r, e) = &arm[k];
            row.extend(w.iter().map(|v| format!("{v:.9}")));
            for i in 0..3 {
                for j in 0..3 {
                    row.push(format!("{:.9}", r[(i, j)]));
                }
            }
            row.extend(e.iter().map(|v| format!("{v:.9}")));
        }
        out += &(row.join(",") + "\n");
    }
    out
}

fn codes(w: &[signmotion_core::demo::Warning]) -> Vec<WarningCode> {
    w.iter().map(|w| w.code).collect()
}

#[test]
fn a_slipping_hand_body_and_a_still_elbow_import_with_warnings_and_retarget_feasible() {
    let text = csv(&left_arm(), &right_arm(40));
    let imp = import_csv(&text, &MocapOptions::default()).expect("imports, with warnings");
    // The left body's fixed offset is estimated; the slipping right one falls back to identity.
    assert!(
        imp.hand_offsets[0].is_some_and(|q| q[0] < 0.99),
        "{:?}",
        imp.hand_offsets
    );
    assert_eq!(imp.hand_offsets[1], Some([1.0, 0.0, 0.0, 0.0]));
    let offset: Vec<_> = imp
        .demo
        .warnings
        .iter()
        .filter(|w| w.code == WarningCode::HandOffsetDefault)
        .collect();
    assert_eq!(offset.len(), 1, "{:?}", imp.demo.warnings);
    assert_eq!(offset[0].path.as_deref(), Some("hand_offset.right"));
    assert!(
        offset[0].message.contains("right hand"),
        "{}",
        offset[0].message
    );

    let demo = imp
        .validate(&ValidationLimits::default())
        .expect("validates");
    assert_eq!(
        codes(&demo.warnings),
        [
            WarningCode::HandOffsetDefault,
            WarningCode::ShoulderFallback
        ],
        "{:?}",
        demo.warnings
    );
    assert_eq!(
        demo.warnings[1].path.as_deref(),
        Some("frames[*].left.shoulder")
    );

    let robot = Robot::builtin("yumi-inspire").unwrap();
    let outcome = retarget(&robot, &demo, &Options::default(), &mut NoObserver).unwrap();
    assert_eq!(
        outcome.status,
        Status::Feasible,
        "{:?}",
        outcome.feasibility
    );
    assert_eq!(
        outcome.warnings, demo.warnings,
        "the result says what it rests on"
    );
}

#[test]
fn strict_import_refuses_the_slipping_hand_body() {
    let text = csv(&left_arm(), &right_arm(40));
    let strict = MocapOptions {
        strict: true,
        ..MocapOptions::default()
    };
    let e = import_csv(&text, &strict).expect_err("strict refuses an ill-conditioned offset");
    assert_eq!(e.path, "hand_offset");
    assert!(e.message.contains("right hand-frame offset"), "{e}");
    // Without the slip the offset is estimated and nothing is assumed about it.
    let imp = import_csv(&csv(&left_arm(), &right_arm(FRAMES)), &strict).unwrap();
    assert!(imp.demo.warnings.is_empty(), "{:?}", imp.demo.warnings);
}

#[test]
fn a_measured_forearm_changing_length_by_half_is_refused_with_frame_and_line() {
    let mut right = right_arm(FRAMES);
    // Frame 57's elbow marker jumps: the forearm is half as long again.
    let (w, _, e) = &mut right[57];
    *e = *w + (*e - *w) * 1.5;
    let imp = import_csv(&csv(&left_arm(), &right), &MocapOptions::default()).unwrap();
    let err = imp
        .validate(&ValidationLimits::default())
        .expect_err("a measured link that changes by half is corrupted data");
    assert_eq!(err.frame, Some(57));
    assert_eq!(err.path, "frames[57].right.wrist");
    // Frame 57 is data row 58, line 59 of the file (after the header).
    assert!(
        err.message.contains("line 59, columns r_wrist_x..z"),
        "{err}"
    );
    assert!(err.message.contains("forearm"), "{err}");
}

#[test]
fn a_non_finite_value_is_refused_with_line_and_column() {
    let text = csv(&left_arm(), &right_arm(FRAMES));
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    let col = header.iter().position(|c| *c == "r_elbow_y").unwrap();
    let mut cells: Vec<String> = lines[12].split(',').map(String::from).collect();
    cells[col] = "NaN".into();
    lines[12] = cells.join(",");
    let e = import_csv(&(lines.join("\n") + "\n"), &MocapOptions::default()).unwrap_err();
    assert_eq!(e.path, "line 13, column r_elbow_y", "{e}");
    assert!(e.message.contains("not a finite number"), "{e}");
}
