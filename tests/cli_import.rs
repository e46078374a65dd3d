//! The command line reads every supported input format: `signmotion import` and `signmotion retarget`
//! on the shared `.pose` clips and mocap CSV, and clear errors (exit status 2 for bad input) on a
//! truncated clip.

mod common;

use std::path::PathBuf;
use std::process::Command;

fn shared() -> Option<PathBuf> {
    common::shared_with("data")
}

fn signmotion(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_signmotion"))
        .args(args)
        .output()
        .expect("run signmotion")
}

/// Regression: `import` and `retarget` read their input as UTF-8 text, so a `.pose` clip (binary)
/// failed with "stream did not contain valid UTF-8" although the HTTP API accepted it.
#[test]
fn import_and_retarget_read_pose_clips() {
    let Some(shared) = shared() else { return };
    let dir = tempfile::tempdir().unwrap();
    let clip = shared.join("data/pose/sign_example_97f.pose");
    let demo = dir.path().join("demo.json");
    let out = signmotion(&[
        "import".as_ref(),
        clip.as_os_str(),
        "-o".as_ref(),
        demo.as_os_str(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&demo).unwrap()).unwrap();
    assert_eq!(doc["format"], "signmotion.demonstration/v1");
    assert_eq!(doc["frames"].as_array().unwrap().len(), 97);
    assert_eq!(doc["name"], "sign_example_97f");

    let result = dir.path().join("result.json");
    let out = signmotion(&[
        "retarget".as_ref(),
        clip.as_os_str(),
        "--points".as_ref(),
        "30".as_ref(),
        "-o".as_ref(),
        result.as_os_str(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&result).unwrap()).unwrap();
    assert_eq!(doc["positions"].as_array().unwrap().len(), 30);
    assert!(doc["feasibility"]["feasible"].is_boolean());
}

#[test]
fn a_truncated_pose_clip_is_a_clear_error_with_status_2() {
    let Some(shared) = shared() else { return };
    let bytes = std::fs::read(shared.join("data/pose/sign_example_97f.pose")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let cut = dir.path().join("cut.pose");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let out = signmotion(&["import".as_ref(), cut.as_os_str()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("cut.pose") && err.contains("truncated"),
        "{err}"
    );
    let out = signmotion(&["retarget".as_ref(), cut.as_os_str()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("truncated"), "{err}");
}

/// `import`, `retarget` and `evaluate` accept the same input options (one definition): each
/// `--help` lists them all, and `retarget` applies a given hand-frame offset to a mocap CSV as
/// `import` does (`retarget` once had only `--mirror`).
#[test]
fn every_command_reading_a_demonstration_takes_the_same_input_options() {
    let options = [
        "--mirror",
        "--hand-offset",
        "--rate",
        "--frame",
        "--column-major",
        "--glove-calibration",
        "--max-frames",
        "--strict",
        "--name",
    ];
    for command in ["import", "retarget", "evaluate"] {
        let out = signmotion(&[command.as_ref(), "--help".as_ref()]);
        assert!(out.status.success());
        let help = String::from_utf8_lossy(&out.stdout);
        for o in options {
            assert!(help.contains(o), "{command} --help lacks {o}:\n{help}");
        }
    }
    let Some(shared) = shared() else { return };
    let csv = shared.join("data/mocap/left_arm_pull_motion.csv");
    let dir = tempfile::tempdir().unwrap();
    let result = dir.path().join("r.json");
    let out = signmotion(&[
        "retarget".as_ref(),
        csv.as_os_str(),
        "--mirror".as_ref(),
        "--hand-offset".as_ref(),
        "identity".as_ref(),
        "--points".as_ref(),
        "20".as_ref(),
        "-o".as_ref(),
        result.as_os_str(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // A bad value is refused naming the option.
    let out = signmotion(&[
        "retarget".as_ref(),
        csv.as_os_str(),
        "--hand-offset".as_ref(),
        "1,2".as_ref(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--hand-offset"));
}
