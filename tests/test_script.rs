//! `scripts/test.sh` on a machine without cargo-nextest (#18): it installs it through cargo, or,
//! told not to install (`SIGNMOTION_NO_INSTALL=1`), stops with a one-line instruction. A fake
//! `cargo` first on `PATH` stands in for a machine that lacks the subcommand; it records what it
//! was asked and fails the install, so the script stops there without touching the network.

use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A `cargo` that knows no `nextest` subcommand, logs its arguments and fails every install.
fn fake_cargo(dir: &Path) -> PathBuf {
    let log = dir.join("cargo.log");
    let script = dir.join("cargo");
    std::fs::write(
        &script,
        format!(
            "#!/bin/sh\necho \"$@\" >> '{}'\ncase \"$1\" in\n  nextest) echo \"error: no such command: \\`nextest\\`\" >&2; exit 101 ;;\n  install) exit 3 ;;\nesac\nexit 0\n",
            log.display()
        ),
    )
    .unwrap();
    std::fs::set_permissions(&script, std::fs::Permissions::from_mode(0o755)).unwrap();
    log
}

fn run_test_sh(dir: &Path, no_install: bool) -> Output {
    let path = format!(
        "{}:{}",
        dir.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let mut cmd = Command::new("bash");
    cmd.arg(concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/test.sh"))
        .env("PATH", path)
        .env("SIGNMOTION_SHARED", dir);
    if no_install {
        cmd.env("SIGNMOTION_NO_INSTALL", "1");
    } else {
        cmd.env_remove("SIGNMOTION_NO_INSTALL");
    }
    cmd.output().unwrap()
}

#[test]
fn test_sh_installs_nextest_through_cargo_when_the_machine_lacks_it() {
    let dir = tempfile::tempdir().unwrap();
    let log = fake_cargo(dir.path());
    let out = run_test_sh(dir.path(), false);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let asked = std::fs::read_to_string(&log).unwrap();
    assert!(
        asked.lines().any(|l| l == "install --locked cargo-nextest"),
        "cargo was asked to install nextest: {asked:?}"
    );
    assert!(stdout.contains("installing cargo-nextest"), "{stdout}");
    // The fake install fails: the script stops there, with its status, and runs no test.
    assert_eq!(out.status.code(), Some(3), "{stdout}");
    assert!(
        !asked.lines().any(|l| l.starts_with("nextest run")),
        "{asked:?}"
    );
}

#[test]
fn test_sh_says_how_to_install_nextest_when_told_not_to_install() {
    let dir = tempfile::tempdir().unwrap();
    let log = fake_cargo(dir.path());
    let out = run_test_sh(dir.path(), true);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(
        lines,
        ["test.sh: cargo-nextest is missing; install it with: cargo install --locked cargo-nextest"],
        "one line saying what to install"
    );
    let asked = std::fs::read_to_string(&log).unwrap();
    assert!(!asked.contains("install"), "nothing installed: {asked:?}");
}
