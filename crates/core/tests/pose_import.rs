//! The MediaPipe Holistic importer on the shared clips, and its errors.

use signmotion_core::pose::format::{Component, PoseFile};
use signmotion_core::pose::{
    import_pose, import_pose_with_report, read_pose, LongGaps, PoseError, PoseImportOptions,
};

fn shared_pose_dir() -> Option<std::path::PathBuf> {
    let root = std::env::var_os("SIGNMOTION_SHARED")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared"));
    let dir = root.join("data/pose");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("skipped: shared data not found at {}", dir.display());
        None
    }
}

const CLIPS: [(&str, usize, f64); 2] = [
    ("sign_example_97f.pose", 97, 25.0),
    ("sign_7bd6dd_91f.pose", 91, 30.0),
];

fn clip(name: &str) -> Option<Vec<u8>> {
    Some(std::fs::read(shared_pose_dir()?.join(name)).expect("read shared clip"))
}

#[test]
fn print_reports() {
    for (name, _, _) in CLIPS {
        let Some(bytes) = clip(name) else { return };
        let (_d, r) = import_pose_with_report(&bytes, &PoseImportOptions::default()).unwrap();
        println!("{name}: {}", serde_json::to_string_pretty(&r).unwrap());
    }
}
