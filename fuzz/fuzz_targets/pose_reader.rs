//! Fuzz the `.pose` reader and the MediaPipe importer: any input must give a value or an error,
//! never a panic, an overflow, or an allocation the input does not justify.
#![no_main]

use libfuzzer_sys::fuzz_target;
use signmotion_core::pose::{import_pose, read_pose, PoseImportOptions};

fuzz_target!(|data: &[u8]| {
    if let Ok(file) = read_pose(data) {
        // What was read must be self-consistent.
        let b = &file.body;
        assert_eq!(b.data.len(), b.frames * b.people * b.points * b.dims);
        assert_eq!(b.confidence.len(), b.frames * b.people * b.points);
        assert_eq!(b.points, file.header.total_points());
    }
    let opts = PoseImportOptions {
        long_gaps: signmotion_core::pose::LongGaps::Bridge,
        ..Default::default()
    };
    if let Ok(demo) = import_pose(data, &opts) {
        for f in &demo.frames {
            for a in [&f.left, &f.right] {
                assert!(a
                    .wrist
                    .iter()
                    .chain(&a.elbow)
                    .chain(&a.wrist_quat)
                    .all(|v| v.is_finite()));
            }
        }
    }
});
