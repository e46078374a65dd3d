//! What the integration tests share: where the shared sample data is.

use std::path::PathBuf;

/// The shared sample data folder (`$SIGNMOTION_SHARED`, else `../shared` beside the repository) when
/// it holds `sub`; otherwise a notice on stderr and `None`, and the calling test returns (skipped).
pub fn shared_with(sub: &str) -> Option<PathBuf> {
    let root = std::env::var_os("SIGNMOTION_SHARED")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared")));
    if root.join(sub).is_dir() {
        Some(root)
    } else {
        eprintln!(
            "skipped: shared data not found at {}",
            root.join(sub).display()
        );
        None
    }
}
