//! The MediaPipe Holistic importer on the shared clips, and its errors.

mod common;

use signmotion_core::pose::format::{Component, PoseFile};
use signmotion_core::pose::{
    import_pose, import_pose_with_report, read_pose, LongGaps, PoseError, PoseImportOptions,
};

fn shared_pose_dir() -> Option<std::path::PathBuf> {
    common::shared_with("data/pose").map(|root| root.join("data/pose"))
}

const CLIPS: [(&str, usize, f64); 2] = [
    ("sign_example_97f.pose", 97, 25.0),
    ("sign_7bd6dd_91f.pose", 91, 30.0),
];

fn clip(name: &str) -> Option<Vec<u8>> {
    Some(std::fs::read(shared_pose_dir()?.join(name)).expect("read shared clip"))
}

/// The file without one component (its points removed from the body too).
fn without_component(f: &PoseFile, name: &str) -> PoseFile {
    let (offset, c) = f.header.component(name).expect("component");
    let (lo, hi) = (offset, offset + c.points.len());
    let mut out = f.clone();
    out.header.components.retain(|c| c.name != name);
    let b = &f.body;
    let keep = |pt: usize| pt < lo || pt >= hi;
    out.body.points = b.points - (hi - lo);
    out.body.data.clear();
    out.body.confidence.clear();
    for fr in 0..b.frames {
        for pt in (0..b.points).filter(|&p| keep(p)) {
            out.body.data.extend_from_slice(b.point(fr, 0, pt));
            out.body.confidence.push(b.confidence(fr, 0, pt));
        }
    }
    out
}

/// Set the confidence of every world point to 0 in frames `range`.
fn drop_world_frames(f: &mut PoseFile, range: std::ops::Range<usize>) {
    let (offset, c) = f.header.component("POSE_WORLD_LANDMARKS").unwrap();
    let n = c.points.len();
    let points = f.body.points;
    for fr in range {
        for pt in offset..offset + n {
            f.body.confidence[fr * points + pt] = 0.0;
        }
    }
}

fn bytes_of(f: &PoseFile) -> Vec<u8> {
    f.to_v0_2_bytes().unwrap()
}

fn norm(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Plausible adult dimensions (m) and the steadiness bound on bone lengths after smoothing: the
/// standard deviation over the clip at most 10 % of the mean (a rigid bone measured by a video
/// estimator; fixed before measuring the clips).
const SHOULDER_WIDTH: (f64, f64) = (0.25, 0.45);
const ARM_BONE: (f64, f64) = (0.15, 0.40);
const MAX_RELATIVE_STD: f64 = 0.10;

#[test]
fn both_clips_import_with_plausible_steady_bodies() {
    for (name, frames, fps) in CLIPS {
        let Some(bytes) = clip(name) else { return };
        // The estimates as filled and smoothed, before the bones are made rigid.
        let raw = PoseImportOptions {
            rigid_bones: false,
            ..Default::default()
        };
        let (demo, report) =
            import_pose_with_report(&bytes, &raw).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(demo.frames.len(), frames, "{name}: every frame is filled");
        assert_eq!(demo.format.as_deref(), Some(signmotion_core::demo::FORMAT));
        for (i, f) in demo.frames.iter().enumerate() {
            assert!(
                (f.t - i as f64 / fps).abs() < 2e-4 * i as f64 + 1e-12,
                "{name} frame {i}: t = {}",
                f.t
            );
            for a in [&f.left, &f.right] {
                let q = a.wrist_quat;
                assert!(
                    ((q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt() - 1.0).abs()
                        < 1e-9
                );
                assert!(a
                    .wrist
                    .iter()
                    .chain(&a.elbow)
                    .chain(a.shoulder.iter().flatten())
                    .all(|v| v.is_finite()));
            }
            let (l, r) = (f.left.shoulder.unwrap(), f.right.shoulder.unwrap());
            let width = norm(l, r);
            assert!(
                width > SHOULDER_WIDTH.0 && width < SHOULDER_WIDTH.1,
                "{name} frame {i}: shoulder width {width}"
            );
            for (side, a) in [("left", &f.left), ("right", &f.right)] {
                let upper = norm(a.shoulder.unwrap(), a.elbow);
                let fore = norm(a.elbow, a.wrist);
                for (what, v) in [("upper arm", upper), ("forearm", fore)] {
                    assert!(
                        v > ARM_BONE.0 && v < ARM_BONE.1,
                        "{name} frame {i}: {side} {what} {v}"
                    );
                }
            }
        }
        let b = &report.bones;
        for (what, s) in [
            ("shoulder width", b.shoulder_width),
            ("left upper arm", b.upper_arm[0]),
            ("right upper arm", b.upper_arm[1]),
            ("left forearm", b.forearm[0]),
            ("right forearm", b.forearm[1]),
        ] {
            println!(
                "{name}: {what}: mean {:.3} m, std {:.3} m ({:.1} %), range {:.3}-{:.3} m",
                s.mean,
                s.std,
                100.0 * s.std / s.mean,
                s.min,
                s.max
            );
            assert!(
                s.std <= MAX_RELATIVE_STD * s.mean,
                "{name}: {what} not steady: {s:?}"
            );
        }
        // With rigid bones (the default): every frame has the clip's median lengths, and the bones
        // keep the directions of the estimates.
        let rigid = import_pose(&bytes, &PoseImportOptions::default()).unwrap();
        let body = rigid.body.as_ref().unwrap();
        let (lu, lf) = (body.upper_arm_length.unwrap(), body.forearm_length.unwrap());
        println!("{name}: rigid upper arm {lu:.3} m, forearm {lf:.3} m (medians of both arms)");
        for (what, v) in [("upper arm", lu), ("forearm", lf)] {
            assert!(v > ARM_BONE.0 && v < ARM_BONE.1, "{name}: {what} {v}");
        }
        for (i, (a, b)) in rigid.frames.iter().zip(&demo.frames).enumerate() {
            for (ra, ea) in [(&a.left, &b.left), (&a.right, &b.right)] {
                let sh = ra.shoulder.unwrap();
                assert!(
                    (norm(sh, ra.elbow) - lu).abs() < 1e-9
                        && (norm(ra.elbow, ra.wrist) - lf).abs() < 1e-9
                );
                let dir = |p: [f64; 3], q: [f64; 3]| {
                    nalgebra::Vector3::from(q) - nalgebra::Vector3::from(p)
                };
                let cos = dir(sh, ra.elbow)
                    .normalize()
                    .dot(&dir(ea.shoulder.unwrap(), ea.elbow).normalize());
                assert!(
                    cos > 1.0 - 1e-9,
                    "{name} frame {i}: upper arm direction changed"
                );
                let cos = dir(ra.elbow, ra.wrist)
                    .normalize()
                    .dot(&dir(ea.elbow, ea.wrist).normalize());
                assert!(
                    cos > 1.0 - 1e-9,
                    "{name} frame {i}: forearm direction changed"
                );
            }
        }
    }
}

#[test]
fn the_torso_frame_has_the_signer_facing_forward() {
    for (name, _, _) in CLIPS {
        let Some(bytes) = clip(name) else { return };
        let demo = import_pose(&bytes, &PoseImportOptions::default()).unwrap();
        let n = demo.frames.len() as f64;
        let mean = |f: &dyn Fn(&signmotion_core::demo::Frame) -> f64| {
            demo.frames.iter().map(f).sum::<f64>() / n
        };
        // Shoulders: left on +y, right on -y, about level and in the frontal plane.
        let ly = mean(&|f| f.left.shoulder.unwrap()[1]);
        let ry = mean(&|f| f.right.shoulder.unwrap()[1]);
        assert!(ly > 0.1 && ry < -0.1, "{name}: shoulders y {ly} {ry}");
        for s in [
            |f: &signmotion_core::demo::Frame| f.left.shoulder.unwrap(),
            |f: &signmotion_core::demo::Frame| f.right.shoulder.unwrap(),
        ] {
            let x = mean(&|f| s(f)[0]);
            let z = mean(&|f| s(f)[2]);
            assert!(
                x.abs() < 0.03 && z.abs() < 0.03,
                "{name}: shoulder x {x} z {z}"
            );
        }
        // Elbows hang below the shoulders; the signing hands are in front of the chest on average.
        let ez = mean(&|f| f.left.elbow[2] + f.right.elbow[2]) / 2.0;
        assert!(ez < -0.05, "{name}: elbows at z {ez}");
        let wx = mean(&|f| f.left.wrist[0].max(f.right.wrist[0]));
        assert!(wx > 0.05, "{name}: most forward wrist at x {wx}");
    }
}

#[test]
fn hands_seen_give_finger_data_and_hand_based_orientation() {
    let Some(bytes) = clip("sign_7bd6dd_91f.pose") else {
        return;
    };
    let (demo, report) = import_pose_with_report(&bytes, &PoseImportOptions::default()).unwrap();
    // The left hand is seen in 90 of 91 frames, the right one never.
    assert_eq!(report.hand_seen_frames, [90, 0]);
    assert_eq!(report.orientation_from_body_frames, [0, 91]);
    assert!(demo
        .frames
        .iter()
        .all(|f| f.left.hand.is_some() && f.right.hand.is_none()));
    assert!(
        report
            .notes
            .iter()
            .any(|n| n.contains("RIGHT hand never seen")),
        "{:?}",
        report.notes
    );
    for f in &demo.frames {
        assert!(f.left.hand.unwrap().iter().all(|c| (0.0..=1.0).contains(c)));
    }
    // The wrist's x axis (toward the middle finger) points away from the elbow on average: the hand
    // continues the forearm.
    let mut along = 0.0;
    for f in &demo.frames {
        let q = signmotion_core::math::quat_from_wxyz(f.left.wrist_quat);
        let x = q * nalgebra::Vector3::x();
        let fore = nalgebra::Vector3::from(f.left.wrist) - nalgebra::Vector3::from(f.left.elbow);
        along += x.dot(&fore.normalize());
    }
    along /= demo.frames.len() as f64;
    assert!(along > 0.5, "mean cos(hand x, forearm) = {along}");
}

#[test]
fn short_dropouts_are_interpolated_long_ones_refused_or_bridged() {
    let Some(bytes) = clip("sign_example_97f.pose") else {
        return;
    };
    let f = read_pose(&bytes).unwrap();
    let reference = import_pose(
        &bytes,
        &PoseImportOptions {
            smoothing: None,
            ..Default::default()
        },
    )
    .unwrap();
    // 4 frames (0.16 s at 25 fps): filled by interpolation, close to the estimates it replaced.
    let mut short = f.clone();
    drop_world_frames(&mut short, 40..44);
    let opts = PoseImportOptions {
        smoothing: None,
        ..Default::default()
    };
    let (demo, report) = import_pose_with_report(&bytes_of(&short), &opts).unwrap();
    assert!(
        report
            .filled_body_frames
            .iter()
            .any(|(p, n)| p == "LEFT_WRIST" && *n == 4),
        "{:?}",
        report.filled_body_frames
    );
    for i in 40..44 {
        let d = norm(demo.frames[i].left.wrist, reference.frames[i].left.wrist);
        assert!(d < 0.05, "frame {i}: filled wrist {d} m from the estimate");
    }
    // 30 frames (1.2 s): refused, saying what and where.
    let mut long = f.clone();
    drop_world_frames(&mut long, 30..60);
    let e = import_pose(&bytes_of(&long), &PoseImportOptions::default()).unwrap_err();
    match &e {
        PoseError::GapTooLong {
            point,
            start,
            frames,
            max,
            ..
        } => {
            assert_eq!((*start, *frames, *max), (30, 30, 10));
            assert!(point.starts_with("LEFT_"), "{point}");
        }
        other => panic!("expected GapTooLong, got {other}"),
    }
    assert!(e.to_string().contains("from frame 30"), "{e}");
    // ... or bridged on request.
    let demo = import_pose(
        &bytes_of(&long),
        &PoseImportOptions {
            long_gaps: LongGaps::Bridge,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(demo.frames.len(), 97);
    // A gap at the start is held (no sample before it).
    let mut lead = f.clone();
    drop_world_frames(&mut lead, 0..5);
    let demo = import_pose(&bytes_of(&lead), &opts).unwrap();
    assert_eq!(demo.frames[0].left.wrist, demo.frames[5].left.wrist);
    // Every frame missing.
    let mut none = f.clone();
    drop_world_frames(&mut none, 0..97);
    assert!(matches!(
        import_pose(&bytes_of(&none), &opts),
        Err(PoseError::NeverSeen { .. })
    ));
}

#[test]
fn files_without_3d_world_landmarks_are_refused_with_what_is_missing() {
    let Some(bytes) = clip("sign_example_97f.pose") else {
        return;
    };
    let f = read_pose(&bytes).unwrap();
    // Reduced holistic: no POSE_WORLD_LANDMARKS.
    let reduced = without_component(&f, "POSE_WORLD_LANDMARKS");
    let e = import_pose(&bytes_of(&reduced), &PoseImportOptions::default()).unwrap_err();
    assert!(
        matches!(&e, PoseError::MissingWorldLandmarks { found } if found.len() == 4),
        "{e}"
    );
    let msg = e.to_string();
    assert!(
        msg.contains("POSE_WORLD_LANDMARKS") && msg.contains("LEFT_HAND_LANDMARKS"),
        "{msg}"
    );
    // OpenPose-like 2-D file: components with format XYC.
    let mut openpose = PoseFile::default();
    openpose.header.version = 0.2;
    openpose.header.dimensions.width = 640;
    openpose.header.dimensions.height = 480;
    openpose.header.components.push(Component {
        name: "pose_keypoints_2d".into(),
        format: "XYC".into(),
        points: (0..25).map(|i| format!("P{i}")).collect(),
        ..Default::default()
    });
    openpose.body = signmotion_core::pose::format::Body {
        fps: 30.0,
        frames: 2,
        people: 1,
        points: 25,
        dims: 2,
        data: vec![1.0; 100],
        confidence: vec![1.0; 50],
    };
    let e = import_pose(&bytes_of(&openpose), &PoseImportOptions::default()).unwrap_err();
    assert!(
        e.to_string().contains("pose_keypoints_2d") && e.to_string().contains("3-D"),
        "{e}"
    );
    // World landmarks stored 2-D only.
    let mut flat = f.clone();
    let i = flat
        .header
        .components
        .iter()
        .position(|c| c.name == "POSE_WORLD_LANDMARKS")
        .unwrap();
    flat.header.components[i].format = "XYKC".into();
    let e = import_pose(&bytes_of(&flat), &PoseImportOptions::default()).unwrap_err();
    assert!(matches!(&e, PoseError::NoDepth { letter: 'Z', .. }), "{e}");
    // A needed point missing.
    let mut renamed = f.clone();
    renamed.header.components[i].points[13] = "ELBOW_L".into();
    let e = import_pose(&bytes_of(&renamed), &PoseImportOptions::default()).unwrap_err();
    assert_eq!(
        e,
        PoseError::MissingPoint {
            component: "POSE_WORLD_LANDMARKS".into(),
            point: "LEFT_ELBOW".into()
        }
    );
    // No video size to undo the scaling.
    let mut nosize = f.clone();
    nosize.header.dimensions.width = 0;
    assert!(matches!(
        import_pose(&bytes_of(&nosize), &PoseImportOptions::default()),
        Err(PoseError::NoVideoSize { .. })
    ));
    // Bad frame rate.
    let mut fps = f.clone();
    fps.body.fps = 0.0;
    assert!(matches!(
        import_pose(&bytes_of(&fps), &PoseImportOptions::default()),
        Err(PoseError::BadFps { .. })
    ));
}

#[test]
fn hand_components_are_optional() {
    let Some(bytes) = clip("sign_example_97f.pose") else {
        return;
    };
    let f = read_pose(&bytes).unwrap();
    let bare = without_component(
        &without_component(&f, "LEFT_HAND_LANDMARKS"),
        "RIGHT_HAND_LANDMARKS",
    );
    let (demo, report) =
        import_pose_with_report(&bytes_of(&bare), &PoseImportOptions::default()).unwrap();
    assert_eq!(report.orientation_from_body_frames, [97, 97]);
    assert!(demo
        .frames
        .iter()
        .all(|f| f.left.hand.is_none() && f.right.hand.is_none()));
    assert!(
        report
            .notes
            .iter()
            .any(|n| n.contains("no LEFT_HAND_LANDMARKS component")),
        "{:?}",
        report.notes
    );
}

#[test]
fn the_demonstration_round_trips_through_json() {
    let Some(bytes) = clip("sign_example_97f.pose") else {
        return;
    };
    let demo = import_pose(
        &bytes,
        &PoseImportOptions {
            name: Some("sign_example".into()),
            ..Default::default()
        },
    )
    .unwrap();
    let json = serde_json::to_string(&demo).unwrap();
    let back: signmotion_core::demo::Demonstration = serde_json::from_str(&json).unwrap();
    assert_eq!(back.frames.len(), demo.frames.len());
    assert_eq!(back.name.as_deref(), Some("sign_example"));
    assert_eq!(
        back.source.as_deref(),
        Some("mediapipe-holistic (.pose v0.2)")
    );
}

#[test]
fn imported_clips_pass_demonstration_validation() {
    use signmotion_core::demo::validate::{validate, ValidationLimits};
    for (name, frames, _) in CLIPS {
        let Some(bytes) = clip(name) else { return };
        let demo = import_pose(&bytes, &PoseImportOptions::default()).unwrap();
        let checked =
            validate(&demo, &ValidationLimits::default()).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(checked.frames.len(), frames);
    }
}

/// The depth interpretation: world z is stored as metres (x and y were multiplied by the video size,
/// z was not). Under the alternative reading (z multiplied by the width like x, so z / width metres)
/// the arms would lose their depth: bone lengths would then vary far more over the clip, since the
/// arms swing toward and away from the camera while signing.
#[test]
fn world_depth_is_metres() {
    for (name, _, _) in CLIPS {
        let Some(bytes) = clip(name) else { return };
        let f = read_pose(&bytes).unwrap();
        let (offset, c) = f.header.component("POSE_WORLD_LANDMARKS").unwrap();
        let (w, h) = (
            f64::from(f.header.dimensions.width),
            f64::from(f.header.dimensions.height),
        );
        let at = |fr: usize, point: &str, zscale: f64| {
            let p = f.body.point(fr, 0, offset + c.point_index(point).unwrap());
            [
                f64::from(p[0]) / w,
                f64::from(p[1]) / h,
                f64::from(p[2]) * zscale,
            ]
        };
        let spread = |zscale: f64| {
            let mut rel = 0.0;
            for (a, b) in [
                ("LEFT_SHOULDER", "LEFT_ELBOW"),
                ("RIGHT_SHOULDER", "RIGHT_ELBOW"),
                ("LEFT_ELBOW", "LEFT_WRIST"),
                ("RIGHT_ELBOW", "RIGHT_WRIST"),
            ] {
                let v: Vec<f64> = (0..f.body.frames)
                    .map(|fr| norm(at(fr, a, zscale), at(fr, b, zscale)))
                    .collect();
                let s = signmotion_core::pose::LengthStats::of(&v);
                rel += s.std / s.mean / 4.0;
            }
            rel
        };
        let (metres, scaled) = (spread(1.0), spread(1.0 / w));
        println!("{name}: mean relative spread of arm bones: z as metres {metres:.3}, z / width {scaled:.3}");
        assert!(metres < scaled, "{name}: {metres} vs {scaled}");
    }
}

/// Review finding (not a fuzzer crash): a format without the confidence letter (e.g. "AXYZ") has
/// one letter more than the stored values, so its Z indexed past the point's data.
#[test]
fn format_letters_beyond_the_stored_values_are_an_error_not_a_panic() {
    let Some(bytes) = clip("sign_example_97f.pose") else {
        return;
    };
    let mut f = read_pose(&bytes).unwrap();
    let i = f
        .header
        .components
        .iter()
        .position(|c| c.name == "POSE_WORLD_LANDMARKS")
        .unwrap();
    f.header.components[i].format = "AXYZ".into();
    let e = import_pose(&bytes_of(&f), &PoseImportOptions::default()).unwrap_err();
    assert!(matches!(&e, PoseError::BadFormat { dims: 3, .. }), "{e}");
}

/// Review finding: the smoothing window is a time span, so an absurd frame rate would make it
/// thousands of frames wide (quadratic cost); frame rates above 1000 fps are refused.
#[test]
fn absurd_frame_rates_are_refused() {
    let Some(bytes) = clip("sign_example_97f.pose") else {
        return;
    };
    let mut f = read_pose(&bytes).unwrap();
    for fps in [5000.0, f32::INFINITY, f32::NAN, -25.0] {
        f.body.fps = fps;
        let e = import_pose(&bytes_of(&f), &PoseImportOptions::default()).unwrap_err();
        assert!(matches!(e, PoseError::BadFps { .. }), "{fps}: {e}");
    }
    f.body.fps = 1000.0;
    assert!(import_pose(&bytes_of(&f), &PoseImportOptions::default()).is_ok());
}

/// Regression: an arm whose hand is never seen used the body model's coarse hand points uncorrected
/// (tens of degrees off). It now borrows the other arm's body-to-hand correction, mirrored through the
/// sagittal plane. Checked by hiding a hand that was seen: the hidden arm's orientation must come out
/// closer to its hand-landmark orientation than the uncorrected body-point estimate is (the importer's
/// own report of the latter, `hand_body_angle_deg[..][0]`).
#[test]
fn a_never_seen_hand_borrows_the_other_arms_mirrored_correction() {
    let Some(bytes) = clip("sign_example_97f.pose") else {
        return;
    };
    let opts = PoseImportOptions::default();
    let (full, report) = import_pose_with_report(&bytes, &opts).unwrap();
    assert!(
        report.hand_seen_frames.iter().all(|&n| n >= 20),
        "this check needs both hands seen: {:?}",
        report.hand_seen_frames
    );
    let file = read_pose(&bytes).unwrap();
    for (side, component) in [(0, "LEFT_HAND_LANDMARKS"), (1, "RIGHT_HAND_LANDMARKS")] {
        let hidden = bytes_of(&without_component(&file, component));
        let (demo, r) = import_pose_with_report(&hidden, &opts).unwrap();
        assert_eq!(r.hand_seen_frames[side], 0);
        assert!(
            r.notes
                .iter()
                .any(|n| n.contains("other arm's correction mirrored")),
            "{:?}",
            r.notes
        );
        let quat = |f: &signmotion_core::demo::Frame| {
            let a = if side == 0 { &f.left } else { &f.right };
            signmotion_core::math::quat_from_wxyz(a.wrist_quat)
        };
        let mean_angle = full
            .frames
            .iter()
            .zip(&demo.frames)
            .map(|(a, b)| quat(a).angle_to(&quat(b)).to_degrees())
            .sum::<f64>()
            / demo.frames.len() as f64;
        let uncorrected = report.hand_body_angle_deg[side].unwrap()[0];
        eprintln!("{component} hidden: {mean_angle:.1} deg from the hand-based orientation (uncorrected body points: {uncorrected:.1} deg)");
        assert!(
            mean_angle < uncorrected,
            "{component} hidden: {mean_angle:.1} deg, no better than the uncorrected {uncorrected:.1} deg"
        );
    }
}
