//! The `.pose` reader on the shared clips, on truncated and corrupted copies, and on fuzz findings.

mod common;

use signmotion_core::pose::format::{read_header_only, FormatError};
use signmotion_core::pose::{import_pose, read_pose, PoseImportOptions};

fn shared_pose_dir() -> Option<std::path::PathBuf> {
    common::shared_with("data/pose").map(|root| root.join("data/pose"))
}

fn clip(name: &str) -> Option<Vec<u8>> {
    Some(std::fs::read(shared_pose_dir()?.join(name)).expect("read shared clip"))
}

const COMPONENTS: [(&str, usize); 5] = [
    ("POSE_LANDMARKS", 33),
    ("FACE_LANDMARKS", 468),
    ("LEFT_HAND_LANDMARKS", 21),
    ("RIGHT_HAND_LANDMARKS", 21),
    ("POSE_WORLD_LANDMARKS", 33),
];

#[test]
fn headers_of_the_shared_clips() {
    for (name, frames, fps, w, h) in [
        ("sign_example_97f.pose", 97, 25.0, 320, 240),
        ("sign_7bd6dd_91f.pose", 91, 30.0, 2688, 1512),
    ] {
        let Some(bytes) = clip(name) else { return };
        let f = read_pose(&bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            (f.header.version - 0.2).abs() < 1e-6,
            "{name}: version {}",
            f.header.version
        );
        assert_eq!(
            (f.header.dimensions.width, f.header.dimensions.height),
            (w, h),
            "{name}"
        );
        assert_eq!(f.body.frames, frames, "{name}");
        assert!(
            (f64::from(f.body.fps) - fps).abs() < 0.01,
            "{name}: fps {}",
            f.body.fps
        );
        assert_eq!(f.body.people, 1, "{name}");
        assert_eq!(f.body.dims, 3, "{name}");
        assert_eq!(
            f.trailing_bytes, 0,
            "{name}: the body must end the file exactly"
        );
        let got: Vec<(&str, usize)> = f
            .header
            .components
            .iter()
            .map(|c| (c.name.as_str(), c.points.len()))
            .collect();
        assert_eq!(got, COMPONENTS, "{name}");
        for c in &f.header.components {
            assert_eq!(c.format, "XYZC", "{name} {}", c.name);
        }
        let hand = &f.header.components[2];
        assert_eq!(hand.points[0], "WRIST");
        assert_eq!(hand.points[9], "MIDDLE_FINGER_MCP");
        assert_eq!(f.header.components[4].points[11], "LEFT_SHOULDER");
        assert_eq!(f.header.components[4].points[16], "RIGHT_WRIST");
        // Limbs index points of their component. (Colours are u16 triples; pose-format's hand
        // colours exceed 255, so no range is checked.)
        for c in &f.header.components {
            assert!(c
                .limbs
                .iter()
                .all(|&(a, b)| (a as usize) < c.points.len() && (b as usize) < c.points.len()));
        }
        let colours: Vec<usize> = f.header.components.iter().map(|c| c.colors.len()).collect();
        assert_eq!(colours, [1, 1, 21, 21, 1], "{name}");
        assert_eq!(read_header_only(&bytes).unwrap(), f.header);
    }
}

#[test]
fn truncated_copies_are_errors_not_panics() {
    for name in ["sign_example_97f.pose", "sign_7bd6dd_91f.pose"] {
        let Some(bytes) = clip(name) else { return };
        let header_len = 14805; // checked below: where the header ends
        let mut cuts: Vec<usize> = (0..header_len + 64).collect();
        cuts.extend((header_len + 64..bytes.len()).step_by(997));
        cuts.push(bytes.len() - 1);
        for cut in cuts {
            let r = read_pose(&bytes[..cut]);
            match r {
                Err(FormatError::Truncated {
                    offset,
                    needed,
                    available,
                    ..
                }) => {
                    assert!(
                        offset + available == cut,
                        "{name} cut {cut}: offset {offset} + available {available}"
                    );
                    assert!(needed > available, "{name} cut {cut}");
                }
                other => panic!("{name} cut at {cut}: expected a truncation error, got {other:?}"),
            }
            assert!(import_pose(&bytes[..cut], &PoseImportOptions::default()).is_err());
        }
        // The body (fps, frames, people, then the arrays) starts where the header's last colour ends.
        let f = read_pose(&bytes).unwrap();
        let body_bytes = 4 + 4 + 2 + f.body.frames * f.body.points * 4 * 4;
        assert_eq!(bytes.len() - body_bytes, header_len, "{name}");
    }
}

/// Overwrite bytes at `at`.
fn patched(bytes: &[u8], at: usize, with: &[u8]) -> Vec<u8> {
    let mut b = bytes.to_vec();
    b[at..at + with.len()].copy_from_slice(with);
    b
}

#[test]
fn corrupted_headers_are_clear_errors() {
    let Some(bytes) = clip("sign_example_97f.pose") else {
        return;
    };
    // Version.
    let e = read_pose(&patched(&bytes, 0, &0.7f32.to_le_bytes())).unwrap_err();
    assert!(
        matches!(e, FormatError::UnknownVersion(v) if (v - 0.7).abs() < 1e-6),
        "{e}"
    );
    assert!(e.to_string().contains("unknown .pose version"), "{e}");
    // Component count 0: nothing to read.
    let e = read_pose(&patched(&bytes, 10, &0u16.to_le_bytes())).unwrap_err();
    assert!(matches!(e, FormatError::Implausible(_)), "{e}");
    // Component count far too large: runs out of header bytes.
    let e = read_pose(&patched(&bytes, 10, &60000u16.to_le_bytes())).unwrap_err();
    assert!(
        matches!(
            e,
            FormatError::Truncated { .. } | FormatError::BadString { .. }
        ),
        "{e}"
    );
    // First component's name length 65535: the name swallows the header and part of the body, and
    // what follows is no longer a header.
    assert!(read_pose(&patched(&bytes, 12, &65535u16.to_le_bytes())).is_err());
    // A point name that is not UTF-8 ("NOSE" is at offset 42).
    assert_eq!(&bytes[42..46], b"NOSE");
    let e = read_pose(&patched(&bytes, 42, &[0xff, 0xfe])).unwrap_err();
    assert!(
        matches!(e, FormatError::BadString { ref what, .. } if what.contains("component 0 (POSE_LANDMARKS) point 0")),
        "{e}"
    );
    // The first component's point count set to 65535: the names run into the rest of the file and
    // the reader fails without allocating 65535 names up front.
    assert!(read_pose(&patched(&bytes, 34, &65535u16.to_le_bytes())).is_err());
    // Frame count u32::MAX: refused against the remaining length, before allocating.
    let header_len = 14805;
    let e = read_pose(&patched(&bytes, header_len + 4, &u32::MAX.to_le_bytes())).unwrap_err();
    match e {
        FormatError::Truncated {
            needed, available, ..
        } => {
            assert!(needed > 1 << 40, "needed {needed}");
            assert_eq!(available, bytes.len() - header_len - 10);
        }
        other => panic!("expected Truncated, got {other:?}"),
    }
}

/// A tiny deterministic generator for the corruption sweep (xorshift64*).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
}

#[test]
fn random_header_corruption_never_panics() {
    let Some(bytes) = clip("sign_example_97f.pose") else {
        return;
    };
    // Keep 3 frames so that each import is quick.
    let f = read_pose(&bytes).unwrap();
    let mut small = f.clone();
    small.body.frames = 3;
    small.body.data.truncate(3 * f.body.points * 3);
    small.body.confidence.truncate(3 * f.body.points);
    let small = small.to_v0_2_bytes().unwrap();
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let (mut ok, mut err) = (0, 0);
    for _ in 0..3000 {
        let mut b = small.clone();
        for _ in 0..1 + rng.next() % 4 {
            let at = (rng.next() % 14830) as usize;
            b[at] = rng.next() as u8;
        }
        match read_pose(&b) {
            Ok(_) => ok += 1,
            Err(_) => err += 1,
        }
        let _ = import_pose(&b, &PoseImportOptions::default());
    }
    // Most single-byte changes hit names, limbs or colours and leave the file readable; many others
    // break the structure. Both kinds must occur for the sweep to have tested anything.
    assert!(ok > 100 && err > 100, "ok {ok}, err {err}");
}

mod round_trip {
    use proptest::prelude::*;
    use signmotion_core::pose::format::{Body, Component, Dimensions, Header, PoseFile};
    use signmotion_core::pose::read_pose;

    fn file() -> impl Strategy<Value = PoseFile> {
        let component = (
            "[A-Z_]{1,12}",
            prop_oneof![Just("XYC"), Just("XYZC")],
            1usize..6,
            proptest::collection::vec((0u16..6, 0u16..6), 0..4),
            proptest::collection::vec(proptest::array::uniform3(0u16..400), 0..3),
        )
            .prop_map(|(name, format, n, limbs, colors)| Component {
                name,
                format: format.to_string(),
                points: (0..n).map(|i| format!("P{i}")).collect(),
                limbs,
                colors,
            });
        (
            proptest::collection::vec(component, 1..4),
            0usize..5,
            1usize..3,
            any::<u16>(),
        )
            .prop_flat_map(|(components, frames, people, width)| {
                let header = Header {
                    version: 0.2,
                    dimensions: Dimensions {
                        width,
                        height: 7,
                        depth: 0,
                    },
                    components,
                };
                let (points, dims) = (header.total_points(), header.dims());
                let n = frames * people * points;
                (
                    Just(header),
                    Just((frames, people, points, dims)),
                    proptest::collection::vec(-1e3f32..1e3, n * dims),
                    proptest::collection::vec(0f32..1.0, n),
                )
            })
            .prop_map(
                |(header, (frames, people, points, dims), data, confidence)| PoseFile {
                    header,
                    body: Body {
                        fps: 24.0,
                        frames,
                        people,
                        points,
                        dims,
                        data,
                        confidence,
                    },
                    trailing_bytes: 0,
                },
            )
    }

    proptest! {
        #[test]
        fn written_files_read_back_identically(f in file()) {
            let bytes = f.to_v0_2_bytes().unwrap();
            prop_assert_eq!(read_pose(&bytes).unwrap(), f.clone());
            // And every proper prefix is an error.
            for cut in [0, bytes.len() / 3, bytes.len() / 2, bytes.len() - 1] {
                prop_assert!(read_pose(&bytes[..cut]).is_err(), "prefix of {} bytes accepted", cut);
            }
        }
    }
}
