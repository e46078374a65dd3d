//! Fuzz the mocap CSV importer and the validation an upload runs after it
//! (`Engine::import_csv`: `import_csv` then `Imported::validate`): any text must give a
//! demonstration or an error naming where, never a panic, a hang or an allocation the input does
//! not justify. Each input is read with three option sets, so one corpus covers the importer's
//! branches (estimated / identity / given offset, mirroring, column-major matrices, gloves).
#![no_main]

use libfuzzer_sys::fuzz_target;
use signmotion_core::demo::mocap::{import_csv, HandOffset, MocapOptions};
use signmotion_core::demo::validate::ValidationLimits;
use signmotion_core::demo::GloveCalibration;

fuzz_target!(|data: &[u8]| {
    // The API refuses a body that is not UTF-8 before the importer sees it.
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let option_sets = [
        MocapOptions::default(),
        MocapOptions {
            mirror: true,
            rotation_column_major: true,
            hand_offset: HandOffset::Identity,
            rate_hz: 120.0,
            ..MocapOptions::default()
        },
        MocapOptions {
            mirror: true,
            strict: true,
            hand_offset: HandOffset::Given([0.5, 0.5, 0.5, 0.5]),
            glove_calibration: Some(GloveCalibration {
                min: vec![0.0; 3],
                max: vec![1.0; 3],
            }),
            ..MocapOptions::default()
        },
    ];
    let limits = ValidationLimits::default();
    for opts in &option_sets {
        let Ok(imported) = import_csv(text, opts) else {
            continue;
        };
        assert_eq!(imported.frame_lines.len(), imported.demo.frames.len());
        for f in &imported.demo.frames {
            for a in [&f.left, &f.right] {
                assert!(a
                    .wrist
                    .iter()
                    .chain(&a.elbow)
                    .chain(&a.wrist_quat)
                    .all(|v| v.is_finite()));
            }
        }
        if let Ok(demo) = imported.validate(&limits) {
            check_validated(&demo);
        }
    }
});

/// What a validated demonstration promises downstream: finite numbers, increasing time, unit
/// quaternions.
fn check_validated(demo: &signmotion_core::demo::Demonstration) {
    assert!(demo.frames.len() >= 2);
    for w in demo.frames.windows(2) {
        assert!(w[1].t > w[0].t);
    }
    for f in &demo.frames {
        assert!(f.t.is_finite());
        for a in [&f.left, &f.right] {
            assert!(a.wrist.iter().chain(&a.elbow).all(|v| v.is_finite()));
            let n: f64 = a.wrist_quat.iter().map(|v| v * v).sum::<f64>().sqrt();
            assert!((n - 1.0).abs() < 1e-9, "quaternion norm {n}");
        }
    }
}
