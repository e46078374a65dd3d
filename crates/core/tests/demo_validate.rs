//! Validation and JSON parsing: every error case gives its error with the right path and frame.

use signmotion_core::demo::shoulder::{fill_missing_shoulders, ShoulderSource, SphereFitOptions};
use signmotion_core::demo::validate::{parse_json, validate, DemoError, ValidationLimits};
use signmotion_core::demo::{
    ArmSample, Demonstration, Frame, GloveCalibration, WarningCode, FORMAT,
};

/// A valid two-armed demonstration: elbows moving on spheres about fixed shoulders, rigid forearms.
fn demo(n: usize) -> Demonstration {
    let frames = (0..n)
        .map(|k| {
            let a = k as f64 / n as f64;
            let arm = |sy: f64| {
                let sh = [0.0, 0.2 * sy, 0.4];
                let (th, ph) = (0.3 + 0.9 * a, 0.6 * (5.0 * a).sin());
                let e = [
                    sh[0] + 0.28 * th.sin() * ph.cos(),
                    sh[1] + 0.28 * sy * th.sin() * ph.sin(),
                    sh[2] - 0.28 * th.cos(),
                ];
                ArmSample {
                    wrist: [e[0] + 0.25, e[1], e[2] + 0.05 * a],
                    wrist_quat: [(0.5 * a).cos(), 0.0, (0.5 * a).sin(), 0.0],
                    elbow: e,
                    shoulder: None,
                    glove: None,
                    hand: None,
                }
            };
            Frame {
                t: k as f64 / 30.0,
                left: arm(1.0),
                right: arm(-1.0),
            }
        })
        .collect();
    Demonstration {
        format: Some(FORMAT.into()),
        name: Some("test".into()),
        frame: Default::default(),
        placement: None,
        body: None,
        glove_calibration: None,
        source: None,
        frames,
        warnings: vec![],
    }
}

fn err(d: &Demonstration) -> DemoError {
    match validate(d, &ValidationLimits::default()) {
        Ok(_) => panic!("should be rejected"),
        Err(e) => e,
    }
}

#[test]
fn valid_demo_passes_and_is_normalised() {
    let mut d = demo(40);
    d.frames[3].left.wrist_quat = [1.01, 0.0, 0.0, 0.0]; // 1 % off: normalised
    d.frames[4].right.wrist_quat = d.frames[4].right.wrist_quat.map(|v| -v); // sign flip: made continuous
    let out = validate(&d, &ValidationLimits::default()).expect("valid");
    assert!((out.frames[3].left.wrist_quat[0] - 1.0).abs() < 1e-15);
    assert_eq!(
        out.frames[4].right.wrist_quat,
        d.frames[4].right.wrist_quat.map(|v| -v)
    );
    // Idempotent, bit for bit.
    assert_eq!(validate(&out, &ValidationLimits::default()).unwrap(), out);
}

#[test]
fn wrong_format_tag() {
    let mut d = demo(5);
    d.format = Some("other/v2".into());
    let e = err(&d);
    assert_eq!((e.path.as_str(), e.frame), ("format", None));
}

#[test]
fn too_few_and_too_many_frames() {
    assert_eq!(err(&demo(1)).path, "frames");
    let limits = ValidationLimits {
        max_frames: 10,
        ..Default::default()
    };
    let e = validate(&demo(11), &limits).unwrap_err();
    assert_eq!(e.path, "frames");
    assert!(e.message.contains("at most 10"), "{e}");
}

#[test]
fn non_finite_number_names_path_and_frame() {
    let mut d = demo(20);
    d.frames[12].left.elbow[1] = f64::NAN;
    let e = err(&d);
    assert_eq!(
        (e.path.as_str(), e.frame),
        ("frames[12].left.elbow[1]", Some(12))
    );
    let mut d = demo(20);
    d.frames[7].t = f64::INFINITY;
    assert_eq!(err(&d).path, "frames[7].t");
}

#[test]
fn quaternion_far_from_unit_is_rejected() {
    let mut d = demo(20);
    d.frames[12].left.wrist_quat = [0.9, 0.0, 0.0, 0.0];
    let e = err(&d);
    assert_eq!(
        (e.path.as_str(), e.frame),
        ("frames[12].left.wrist_quat", Some(12))
    );
    assert!(e.message.contains("norm 0.9"), "{e}");
}

#[test]
fn time_not_strictly_increasing() {
    let mut d = demo(20);
    d.frames[5].t = d.frames[4].t;
    let e = err(&d);
    assert_eq!((e.path.as_str(), e.frame), ("frames[5].t", Some(5)));
}

#[test]
fn glove_needs_consistent_calibration() {
    let mut d = demo(10);
    d.frames[2].right.glove = Some(vec![0.5; 14]);
    assert_eq!(err(&d).path, "frames[2].right.glove");
    d.glove_calibration = Some(GloveCalibration {
        min: vec![0.0; 14],
        max: vec![1.0; 14],
    });
    validate(&d, &ValidationLimits::default()).expect("consistent glove");
    d.frames[3].right.glove = Some(vec![0.5; 13]);
    let e = err(&d);
    assert_eq!(
        (e.path.as_str(), e.frame),
        ("frames[3].right.glove", Some(3))
    );
    d.frames[3].right.glove = None;
    d.glove_calibration.as_mut().unwrap().max[4] = 0.0;
    assert_eq!(err(&d).path, "glove_calibration.max[4]");
}

#[test]
fn hand_closure_out_of_range() {
    let mut d = demo(10);
    d.frames[6].left.hand = Some([0.0, 0.2, 1.5, 0.0, 0.0, 0.0]);
    assert_eq!(err(&d).path, "frames[6].left.hand[2]");
}

#[test]
fn forearm_length_change_is_caught_at_its_frame() {
    let mut d = demo(30);
    // A 40 % longer forearm in one frame (a swapped marker).
    let (w, e) = (d.frames[17].right.wrist, d.frames[17].right.elbow);
    d.frames[17].right.wrist = [
        e[0] + 1.4 * (w[0] - e[0]),
        e[1] + 1.4 * (w[1] - e[1]),
        e[2] + 1.4 * (w[2] - e[2]),
    ];
    let e = err(&d);
    assert_eq!(
        (e.path.as_str(), e.frame),
        ("frames[17].right.wrist", Some(17))
    );
    assert!(e.message.contains("forearm"), "{e}");
}

#[test]
fn upper_arm_length_change_with_recorded_and_estimated_shoulders() {
    // Recorded shoulders: move one shoulder 15 cm up (upper arm 0.28 -> about 0.42).
    let mut d = demo(30);
    for f in &mut d.frames {
        f.left.shoulder = Some([0.0, 0.2, 0.4]);
        f.right.shoulder = Some([0.0, -0.2, 0.4]);
    }
    validate(&d, &ValidationLimits::default()).expect("rigid upper arms");
    d.frames[9].left.shoulder = Some([0.0, 0.2, 0.55]);
    let e = err(&d);
    assert_eq!(
        (e.path.as_str(), e.frame),
        ("frames[9].left.elbow", Some(9))
    );
    assert!(e.message.contains("upper arm"), "{e}");
    // Estimated shoulders: the elbow jumps off its sphere (and the wrist with it, forearm rigid).
    let mut d = demo(30);
    let mut filled = d.clone();
    let src = fill_missing_shoulders(&mut filled, &SphereFitOptions::default());
    assert_eq!(src, [ShoulderSource::SphereFit; 2]);
    let s = filled.frames[0].left.shoulder.unwrap();
    assert!(
        (s[0] - 0.0).abs() < 1e-9 && (s[1] - 0.2).abs() < 1e-9 && (s[2] - 0.4).abs() < 1e-9,
        "{s:?}"
    );
    for f in [&mut d.frames[21].left] {
        for i in 0..3 {
            let off = [0.0, 0.0, -0.12][i];
            f.elbow[i] += off;
            f.wrist[i] += off;
        }
    }
    // An estimate that wanders is a warning naming the frames, not a refusal ...
    let ok = validate(&d, &ValidationLimits::default()).expect("an estimate wanders: a warning");
    let w: Vec<_> = ok
        .warnings
        .iter()
        .filter(|w| w.code == WarningCode::UpperArmWanders)
        .collect();
    assert_eq!(w.len(), 1, "{:?}", ok.warnings);
    assert_eq!(w[0].path.as_deref(), Some("frames[*].left.elbow"));
    assert_eq!(w[0].frames, Some([21, 21]));
    assert!(
        w[0].message.contains("estimated shoulder"),
        "{}",
        w[0].message
    );
    // ... validating again adds it once only ...
    assert_eq!(validate(&ok, &ValidationLimits::default()).unwrap(), ok);
    // ... and the strict check refuses it as before.
    let strict = ValidationLimits {
        strict: true,
        ..ValidationLimits::default()
    };
    let e = validate(&d, &strict).expect_err("strict refuses a wandering estimate");
    assert_eq!(
        (e.path.as_str(), e.frame),
        ("frames[21].left.elbow", Some(21))
    );
    assert!(e.message.contains("estimated shoulder"), "{e}");
}

#[test]
fn shoulder_in_some_frames_only() {
    let mut d = demo(10);
    d.frames[0].left.shoulder = Some([0.0, 0.2, 0.4]);
    let e = err(&d);
    assert_eq!(
        (e.path.as_str(), e.frame),
        ("frames[1].left.shoulder", Some(1))
    );
}

#[test]
fn json_round_trip_and_errors_with_path_line_column() {
    let d = demo(4);
    let text = serde_json::to_string_pretty(&d).unwrap();
    assert_eq!(parse_json(&text).unwrap(), d);

    // A quaternion with 3 numbers, in frame 2.
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["frames"][2]["left"]["wrist_quat"] = serde_json::json!([1.0, 0.0, 0.0]);
    let bad = serde_json::to_string_pretty(&v).unwrap();
    let e = parse_json(&bad).unwrap_err();
    assert_eq!(e.frame, Some(2));
    assert!(e.path.starts_with("frames[2].left.wrist_quat"), "{e}");
    // frames[2].left is the 5th hand in the document.
    let line = bad
        .lines()
        .enumerate()
        .filter(|(_, l)| l.contains("\"wrist_quat\""))
        .nth(4)
        .unwrap()
        .0;
    assert!(e.message.contains("line "), "{e}");
    // The reported line is within the quaternion's lines (it is reported where the array ends).
    let reported: usize = e
        .message
        .split("line ")
        .nth(1)
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        reported > line && reported < line + 8,
        "line {reported} vs wrist_quat at {}",
        line + 1
    );

    // An unknown field.
    v = serde_json::from_str(&text).unwrap();
    v["frames"][1]["right"]["wrist_pos"] = serde_json::json!([0.0, 0.0, 0.0]);
    let e = parse_json(&serde_json::to_string(&v).unwrap()).unwrap_err();
    assert_eq!(e.frame, Some(1));
    assert!(e.path.starts_with("frames[1].right"), "{e}");
    assert!(e.message.contains("wrist_pos"), "{e}");

    // A missing field, and broken syntax.
    let e = parse_json(r#"{"frames": [{"t": 0}]}"#).unwrap_err();
    assert_eq!(e.frame, Some(0));
    assert!(e.message.contains("left"), "{e}");
    let e = parse_json("{\"frames\": [\n  {\"t\": 0,,}]}").unwrap_err();
    assert!(e.message.contains("line 2"), "{e}");
}
