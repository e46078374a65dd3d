//! What fuzzing the readers of outside input found (fuzz/README.md): each test guards one defect,
//! an input that was misread, made a reader hang, or passed validation with numbers that overflow.

use signmotion_core::demo::mocap::{import_csv, MocapOptions};
use signmotion_core::demo::shoulder::{fit_sphere, SphereFitOptions};
use signmotion_core::demo::validate::{parse_json, validate, ValidationLimits};
use signmotion_core::robot::mesh::read_stl;
use signmotion_core::robot::{acm, Robot, RobotError};
use std::time::{Duration, Instant};

const URDF: &str = include_str!("../../../assets/robots/yumi-inspire/yumi_inspire.urdf");
const TOML: &str = include_str!("../../../assets/robots/yumi-inspire/robot.toml");

/// A binary STL of one tetrahedron with the given 80-byte header text.
fn binary_tetra(header: &[u8]) -> Vec<u8> {
    let tris: [[[f32; 3]; 3]; 4] = [
        [[0., 0., 0.], [0., 1., 0.], [1., 0., 0.]],
        [[0., 0., 0.], [1., 0., 0.], [0., 0., 1.]],
        [[0., 0., 0.], [0., 0., 1.], [0., 1., 0.]],
        [[1., 0., 0.], [0., 1., 0.], [0., 0., 1.]],
    ];
    let mut b = header.to_vec();
    b.resize(80, b' ');
    b.extend_from_slice(&(tris.len() as u32).to_le_bytes());
    for t in &tris {
        b.extend_from_slice(&[0u8; 12]);
        for v in t {
            for x in v {
                b.extend_from_slice(&x.to_le_bytes());
            }
        }
        b.extend_from_slice(&[0, 0]);
    }
    b
}

/// stl_io takes any file whose first line starts with "solid " for ASCII; exporters write
/// "solid <name>" into binary headers, and a header line that ends (a newline) before a byte that
/// is not UTF-8 made a well-formed binary STL "not a readable STL".
#[test]
fn a_binary_stl_whose_header_says_solid_is_read_as_binary() {
    for header in [
        &b"solid part\n"[..],
        b"solid exported by a CAD tool\r\n",
        b"solid x",
    ] {
        let m = read_stl(&binary_tetra(header), "part.stl")
            .unwrap_or_else(|e| panic!("{:?}: {e}", String::from_utf8_lossy(header)));
        assert_eq!(m.triangles.len(), 4);
        assert_eq!(m.vertices.len(), 4);
    }
    // An ASCII file is still read as ASCII.
    let ascii =
        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n\
                 endloop\nendfacet\nendsolid t\n";
    assert_eq!(
        read_stl(ascii.as_bytes(), "t.stl").unwrap().triangles.len(),
        1
    );
}

/// The header's columns were compared with every earlier one (quadratic): 200,000 distinct names
/// took more than 60 s (a 16 MB upload holds millions). They are looked up by hash now.
#[test]
fn a_csv_header_of_many_columns_is_read_in_linear_time() {
    let mut text: String = (0..200_000).map(|i| format!("c{i},")).collect();
    text.push_str("l_wrist_x\n");
    let start = Instant::now();
    let e = import_csv(&text, &MocapOptions::default()).unwrap_err();
    assert!(
        start.elapsed() < Duration::from_secs(5),
        "{:?}",
        start.elapsed()
    );
    assert_eq!(e.path, "line 1, column l_wrist_y", "{e}");
}

/// A two-armed demonstration whose positions are all multiplied by `scale`.
fn scaled_demo(scale: f64) -> String {
    let frames: Vec<String> = (0..6)
        .map(|k| {
            let a = 0.3 * k as f64;
            let arm = |s: f64| {
                let e = [0.3 * a.sin(), s * (0.2 + 0.1 * a.cos()), 0.1 * a];
                let w = [e[0] + 0.25, e[1], e[2]];
                format!(
                    r#"{{"wrist": [{}, {}, {}], "wrist_quat": [1, 0, 0, 0], "elbow": [{}, {}, {}]}}"#,
                    w[0] * scale,
                    w[1] * scale,
                    w[2] * scale,
                    e[0] * scale,
                    e[1] * scale,
                    e[2] * scale
                )
            };
            format!(
                r#"{{"t": {}, "left": {}, "right": {}}}"#,
                k as f64 / 30.0,
                arm(1.0),
                arm(-1.0)
            )
        })
        .collect();
    format!(r#"{{"frames": [{}]}}"#, frames.join(", "))
}

/// Positions of 1e200 m squared overflow: the forearm length was infinite, its deviation from
/// the median NaN (which passes every comparison), and such a demonstration validated (with a
/// fallback shoulder "above" the elbows). Positions beyond 1000 m are now refused, naming the
/// field.
#[test]
fn positions_whose_squares_overflow_are_refused_not_validated_forever() {
    let limits = ValidationLimits::default();
    assert!(validate(&parse_json(&scaled_demo(1.0)).unwrap(), &limits).is_ok());
    for scale in [1e4, 1e200, 1e300] {
        let demo = parse_json(&scaled_demo(scale)).unwrap();
        let e = validate(&demo, &limits).unwrap_err();
        assert_eq!(e.frame, Some(0), "{e}");
        assert!(e.path.starts_with("frames[0].left."), "{e}");
        assert!(e.message.contains("positions are in metres"), "{e}");
    }
    let e = validate(
        &parse_json(&scaled_demo(1.0).replacen(
            r#"{"frames""#,
            r#"{"body": {"upper_arm_length": 1e300}, "frames""#,
            1,
        ))
        .unwrap(),
        &limits,
    )
    .unwrap_err();
    assert_eq!(e.path, "body.upper_arm_length", "{e}");
}

/// A guard behind the one above: the sphere fit gives up (no shoulder fitted) on points whose
/// covariance is not finite before its eigen-decomposition (nalgebra's `SymmetricEigen::new`
/// iterates without a bound), which now has a bounded iteration count too.
#[test]
fn the_shoulder_fit_of_points_whose_squares_overflow_gives_up() {
    let pts: Vec<_> = (0..8)
        .map(|k| {
            let a = k as f64;
            nalgebra::Vector3::new(a.sin(), a.cos(), 0.1 * a) * 1e200
        })
        .collect();
    assert!(fit_sphere(&pts, &SphereFitOptions::default()).is_none());
}

/// Eq. 8 divides by max - min and the glove angle's difference to min: with bounds of 1e308 these
/// overflowed to inf / inf = NaN, a NaN joint angle. Magnitudes above 1e100 are refused.
#[test]
fn glove_values_whose_differences_overflow_are_refused() {
    let demo = |cal: &str, g: &str| {
        let mut text = scaled_demo(1.0).replace(r#""elbow""#, &format!(r#""glove": {g}, "elbow""#));
        text = text.replacen(
            r#"{"frames""#,
            &format!(r#"{{"glove_calibration": {cal}, "frames""#),
            1,
        );
        validate(&parse_json(&text).unwrap(), &ValidationLimits::default())
    };
    assert!(demo(r#"{"min": [0], "max": [90]}"#, "[45]").is_ok());
    let e = demo(r#"{"min": [-1e308], "max": [1e308]}"#, "[45]").unwrap_err();
    assert_eq!(e.path, "glove_calibration.min[0]", "{e}");
    let e = demo(r#"{"min": [0], "max": [90]}"#, "[1e300]").unwrap_err();
    assert_eq!(e.path, "frames[0].left.glove[0]", "{e}");
}

/// A URDF `<mesh scale>` of 1e300 made the link's vertices infinite, and loading the robot never
/// returned (not within 60 s). The scaled mesh is refused, naming the file
/// and the link.
#[test]
fn a_mesh_scaled_beyond_a_kilometre_is_refused() {
    let file = "package://yumi_description/meshes/coarse/link_1.stl";
    let scaled = URDF.replacen(
        &format!(r#"<mesh filename="{file}"/>"#),
        &format!(r#"<mesh filename="{file}" scale="1e300 1e300 1e300"/>"#),
        1,
    );
    assert_ne!(scaled, URDF);
    let meshes = Robot::builtin_meshes("yumi-inspire").unwrap();
    let e = Robot::load("scaled", &scaled, TOML, None, &meshes).unwrap_err();
    let RobotError::Mesh { file: f, message } = &e else {
        panic!("{e}");
    };
    assert_eq!(f, file);
    assert!(message.contains("beyond the 1000 m allowed"), "{e}");
}

/// Found by the `demo_json` target: a syntax or shape error under an empty key at the top of the
/// document (`{"name": "x", ""h}`) had the empty path; it is at the document, `$`.
#[test]
fn an_error_under_an_empty_top_level_key_is_at_the_document() {
    for text in [r#"{"name": "x", ""h}"#, r#"{"": 1, "frames": []}"#] {
        let e = parse_json(text).unwrap_err();
        assert_eq!(e.path, "$", "{text}: {e}");
    }
}

/// Found by the `srdf_reader` target: a link name holding a line break (`&#10;` in the SRDF read)
/// was written back literally, and an XML reader turns a literal line break in an attribute into
/// a space: the written SRDF named another link. Tabs and line breaks are escaped now, and a
/// comment of "---" no longer holds "--".
#[test]
fn an_srdf_written_back_reads_to_the_same_pairs() {
    let xml = r#"<robot name="r"><disable_collisions link1="a&#10;b" link2="c&#9;d&#13;" reason="x"/></robot>"#;
    let pairs = acm::parse_srdf(xml).unwrap();
    assert_eq!(pairs[0].link1, "a\nb");
    let written = acm::write_srdf("r", &pairs, "a comment --- with dashes");
    assert_eq!(acm::parse_srdf(&written).unwrap(), pairs, "{written}");
}
