//! The mocap CSV importer: the shared recordings (mirrored to two arms) and the error cases.

mod common;

use nalgebra::{Matrix3, Vector3};
use signmotion_core::demo::mocap::{import_csv, HandOffset, MocapOptions};
use signmotion_core::demo::validate::{validate, ValidationLimits};
use signmotion_core::demo::{DemoFrame, Side};
use signmotion_core::math::quat_from_wxyz;

fn shared_dir() -> Option<std::path::PathBuf> {
    common::shared_with("data/mocap")
}

fn rot(q: [f64; 4]) -> Matrix3<f64> {
    quat_from_wxyz(q).to_rotation_matrix().into_inner()
}

/// Every shared recording, mirrored, is a valid two-armed demonstration in the robot's base frame;
/// the right arm is the exact mirror image of the left (positions to 1e-15, rotations S R S to 1e-12);
/// the estimated hand frame's x axis is the mean forearm direction in the hand frame.
#[test]
fn every_shared_mocap_file_imports_mirrored_and_validates() {
    let Some(dir) = shared_dir() else { return };
    let mut files: Vec<_> = std::fs::read_dir(dir.join("data/mocap"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "csv"))
        .collect();
    files.sort();
    assert_eq!(files.len(), 4, "the README lists four recordings");
    let s = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0));
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let opts = MocapOptions {
            mirror: true,
            ..Default::default()
        };
        let imp = import_csv(&text, &opts).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        assert_eq!(imp.mirrored, Some(Side::Right));
        let demo = validate(&imp.demo, &ValidationLimits::default())
            .unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        assert_eq!(demo.frame, DemoFrame::RobotBase);
        // The JSON document round-trips and re-validates to itself, bit for bit.
        let text2 = serde_json::to_string_pretty(&demo).unwrap();
        let back = signmotion_core::demo::validate::parse_json(&text2).unwrap();
        assert_eq!(back, demo);
        let again = validate(&back, &ValidationLimits::default()).unwrap();
        for (k, (a, b)) in again.frames.iter().zip(&demo.frames).enumerate() {
            assert_eq!(a, b, "frame {k}");
        }
        assert_eq!(again, demo);
        let rows = text.lines().filter(|l| !l.trim().is_empty()).count() - 1;
        assert_eq!(demo.frames.len(), rows);
        assert!(
            (demo.frames[1].t - 1.0 / 30.0).abs() < 1e-15,
            "uniform at 30 Hz by default"
        );
        let spread = imp.offset_spread[0].unwrap();
        println!(
            "{}: {} frames, forearm-to-hand-x RMS angle {:.1} deg",
            f.display(),
            rows,
            spread.to_degrees()
        );
        let mut mean_fore_in_hand = Vector3::zeros();
        for fr in &demo.frames {
            let (l, r) = (&fr.left, &fr.right);
            assert_eq!(r.wrist, [l.wrist[0], -l.wrist[1], l.wrist[2]]);
            assert_eq!(r.elbow, [l.elbow[0], -l.elbow[1], l.elbow[2]]);
            let (rl, rr) = (rot(l.wrist_quat), rot(r.wrist_quat));
            assert!((rr - s * rl * s).norm() < 1e-12);
            assert!((rr.determinant() - 1.0).abs() < 1e-12);
            // Canonical y of the mirrored (right) hand is minus the mirror image of the left hand's y.
            assert!((rr.column(1) + s * rl.column(1)).norm() < 1e-12);
            mean_fore_in_hand +=
                rl.transpose() * (Vector3::from(l.wrist) - Vector3::from(l.elbow)).normalize();
        }
        // Estimated offset: the mean forearm direction, seen from the canonical hand frame, is +x.
        let m = mean_fore_in_hand / demo.frames.len() as f64;
        assert!(m.x > 0.5 && m.y.abs() < 1e-9 && m.z.abs() < 1e-9, "{m:?}");
    }
}

#[test]
fn estimated_offset_recovers_a_known_offset() {
    // Synthetic: canonical x exactly along the forearm; the body frame is rotated by a known offset
    // that has no roll about x, so the smallest-rotation estimate can recover it exactly.
    let off = nalgebra::Rotation3::rotation_between(&Vector3::x(), &Vector3::new(0.3, -0.5, 0.8))
        .unwrap()
        .into_inner();
    let mut text = String::from("l_wrist_x,l_wrist_y,l_wrist_z,l_wrist_R00,l_wrist_R01,l_wrist_R02,l_wrist_R10,l_wrist_R11,l_wrist_R12,l_wrist_R20,l_wrist_R21,l_wrist_R22,l_elbow_x,l_elbow_y,l_elbow_z\n");
    for k in 0..20 {
        let a = k as f64 * 0.1;
        let canon =
            nalgebra::Rotation3::from_euler_angles(0.2 * a, -0.3 + 0.1 * a, 0.5 * a).into_inner();
        let body = canon * off.transpose();
        let e = Vector3::new(0.0, 0.2 + 0.01 * a, 0.1);
        let w = e + canon.column(0) * 0.22;
        let m: Vec<String> = (0..3)
            .flat_map(|i| (0..3).map(move |j| (i, j)))
            .map(|(i, j)| format!("{}", body[(i, j)]))
            .collect();
        text += &format!(
            "{},{},{},{},{},{},{}\n",
            w.x,
            w.y,
            w.z,
            m.join(","),
            e.x,
            e.y,
            e.z
        );
    }
    let imp = import_csv(
        &text,
        &MocapOptions {
            mirror: true,
            ..Default::default()
        },
    )
    .unwrap();
    let got = rot(imp.hand_offsets[0].unwrap());
    assert!((got - off).norm() < 1e-9, "{got} vs {off}");
    assert!(imp.offset_spread[0].unwrap() < 1e-6);
}

const HEADER: &str = "frame,l_wrist_x,l_wrist_y,l_wrist_z,l_wrist_qw,l_wrist_qx,l_wrist_qy,l_wrist_qz,l_elbow_x,l_elbow_y,l_elbow_z";

fn rows(n: usize) -> Vec<String> {
    (0..n)
        .map(|k| {
            format!(
                "{k},0.3,0.2,{},1,0,0,0,0.05,0.2,{}",
                0.01 * k as f64,
                0.01 * k as f64
            )
        })
        .collect()
}

fn csv(header: &str, rows: &[String]) -> String {
    format!("{header}\n{}\n", rows.join("\n"))
}

#[test]
fn quaternion_columns_given_offset_and_time_column() {
    let mut r = rows(5);
    let text = csv(
        &format!("{HEADER},t"),
        &r.iter()
            .enumerate()
            .map(|(k, l)| format!("{l},{}", 0.5 * k as f64))
            .collect::<Vec<_>>(),
    );
    let opts = MocapOptions {
        mirror: true,
        hand_offset: HandOffset::Given([0.0, 0.0, 0.0, 1.0]),
        ..Default::default()
    };
    let imp = import_csv(&text, &opts).unwrap();
    assert_eq!(imp.demo.frames[3].t, 1.5);
    // Body identity times a half turn about z.
    let q = imp.demo.frames[0].left.wrist_quat;
    assert!(
        (rot(q) - Matrix3::from_diagonal(&Vector3::new(-1.0, -1.0, 1.0))).norm() < 1e-12,
        "{q:?}"
    );
    r.truncate(1);
    let e = import_csv(&csv(HEADER, &r), &opts).unwrap_err();
    assert_eq!(e.path, "frames");
}

#[test]
fn errors_name_line_and_column() {
    let opts = MocapOptions {
        mirror: true,
        ..Default::default()
    };
    // A bad number on data row 3 = line 4.
    let mut r = rows(6);
    r[2] = r[2].replacen("0.2", "abc", 1);
    let e = import_csv(&csv(HEADER, &r), &opts).unwrap_err();
    assert_eq!(e.path, "line 4, column l_wrist_y", "{e}");
    // A non-finite number.
    let mut r = rows(6);
    r[4] = r[4].replacen("0.05", "NaN", 1);
    assert_eq!(
        import_csv(&csv(HEADER, &r), &opts).unwrap_err().path,
        "line 6, column l_elbow_x"
    );
    // A short row.
    let mut r = rows(6);
    r[1] = "1,0.3".into();
    let e = import_csv(&csv(HEADER, &r), &opts).unwrap_err();
    assert_eq!(e.path, "line 3");
    assert!(e.message.contains("2 fields"), "{e}");
    // A missing column, an unknown column, a bad quaternion.
    let h = HEADER.replace(",l_elbow_z", "");
    let r: Vec<String> = rows(4)
        .iter()
        .map(|l| l.rsplitn(2, ',').nth(1).unwrap().to_string())
        .collect();
    assert_eq!(
        import_csv(&csv(&h, &r), &opts).unwrap_err().path,
        "line 1, column l_elbow_z"
    );
    let h = HEADER.replace("l_elbow_z", "l_elbow_zz");
    assert_eq!(
        import_csv(&csv(&h, &rows(4)), &opts).unwrap_err().path,
        "line 1, column l_elbow_zz"
    );
    let mut r = rows(6);
    r[3] = r[3].replacen(",1,0,0,0,", ",2,0,0,0,", 1);
    assert_eq!(
        import_csv(&csv(HEADER, &r), &opts).unwrap_err().path,
        "line 5, column l_wrist_qw"
    );
    // A rotation matrix that is not a rotation (a reflection).
    let h = "l_wrist_x,l_wrist_y,l_wrist_z,l_wrist_R00,l_wrist_R01,l_wrist_R02,l_wrist_R10,l_wrist_R11,l_wrist_R12,l_wrist_R20,l_wrist_R21,l_wrist_R22,l_elbow_x,l_elbow_y,l_elbow_z";
    let mut r: Vec<String> = (0..4)
        .map(|k| format!("0.3,0.2,{k},1,0,0,0,1,0,0,0,1,0.05,0.2,{k}"))
        .collect();
    r[2] = "0.3,0.2,2,1,0,0,0,-1,0,0,0,1,0.05,0.2,2".into();
    assert_eq!(
        import_csv(&csv(h, &r), &opts).unwrap_err().path,
        "line 4, column l_wrist_R00"
    );
    // One arm without --mirror.
    let e = import_csv(&csv(HEADER, &rows(4)), &MocapOptions::default()).unwrap_err();
    assert!(e.message.contains("--mirror"), "{e}");
}
