//! What the integration tests share: where the shared sample data is, a deterministic generator of
//! random configurations, and the mirrored mocap demonstrations (also moved across the midline).
#![allow(dead_code)]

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

/// Small deterministic generator (xorshift64*).
pub struct Rng(pub u64);

impl Rng {
    /// Uniform in [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545F4914F6CDD1D) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A configuration uniform within the robot's position limits.
    pub fn config(&mut self, r: &signmotion_core::robot::Robot) -> Vec<f64> {
        (0..r.dof())
            .map(|i| r.lower()[i] + (r.upper()[i] - r.lower()[i]) * self.next())
            .collect()
    }

    /// A random configuration of the arms within their limits, the hands at home (random finger
    /// angles put neighbouring fingers' proxies into each other almost always).
    pub fn arm_config(&mut self, r: &signmotion_core::robot::Robot) -> Vec<f64> {
        let mut q = self.config(r);
        let home = r.home();
        for side in signmotion_core::demo::Side::BOTH {
            for j in r.hand_joints(side) {
                q[j] = home[j];
            }
        }
        q
    }
}

/// A one-armed mocap recording made two-armed by mirroring the left arm through the sagittal plane
/// (y -> -y), as the engine's and the baselines' tests use them.
pub fn mirrored_mocap(path: &std::path::Path) -> signmotion_core::demo::Demonstration {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    signmotion_core::demo::mocap::import_csv(
        &text,
        &signmotion_core::demo::mocap::MocapOptions {
            mirror: true,
            ..Default::default()
        },
    )
    .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
    .demo
}

/// The mirrored capture with both arms moved towards the midline by `scale` times the mean lateral
/// position of the left wrist: at `scale` 1 the wrists' mean paths meet, beyond it they cross.
pub fn crossing(
    demo: &signmotion_core::demo::Demonstration,
    scale: f64,
) -> signmotion_core::demo::Demonstration {
    let n = demo.frames.len() as f64;
    let dy = demo.frames.iter().map(|f| f.left.wrist[1]).sum::<f64>() / n;
    let mut d = demo.clone();
    for f in &mut d.frames {
        f.left.wrist[1] -= scale * dy;
        f.left.elbow[1] -= scale * dy;
        f.right.wrist[1] += scale * dy;
        f.right.elbow[1] += scale * dy;
    }
    d
}
