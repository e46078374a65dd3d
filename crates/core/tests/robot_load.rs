//! Loading robots: bad URDFs and configurations give clear errors naming the element; hostile XML
//! is rejected before urdf-rs sees it.

use signmotion_core::robot::{Robot, RobotError};

const URDF: &str = include_str!("../../../assets/robots/yumi-inspire/yumi_inspire.urdf");
const TOML: &str = include_str!("../../../assets/robots/yumi-inspire/robot.toml");

/// Loads a variant of the built-in robot's URDF and configuration, with its meshes.
fn load(id: &str, urdf: &str, toml: &str) -> Result<Robot, RobotError> {
    let meshes = Robot::builtin_meshes("yumi-inspire").unwrap();
    Robot::load(id, urdf, toml, None, &meshes)
}

fn err(urdf: &str, toml: &str) -> String {
    match load("test", urdf, toml) {
        Ok(_) => panic!("loading should fail"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn builtin_loads_and_unknown_ids_are_rejected() {
    assert!(Robot::builtin("yumi-inspire").is_ok());
    assert_eq!(Robot::builtin_ids(), ["yumi-inspire"]);
    let e = Robot::builtin("nao").unwrap_err();
    assert!(matches!(e, RobotError::UnknownRobot(..)), "{e}");
    assert!(e.to_string().contains("yumi-inspire"), "{e}");
}

#[test]
fn deeply_nested_xml_is_an_error_not_a_stack_overflow() {
    // ~4000 nested elements used to overflow a 2 MiB stack (tokio's default) inside urdf-rs.
    let depth = 4000;
    let mut xml = String::from("<robot name=\"deep\"><link name=\"a\">");
    for _ in 0..depth {
        xml.push_str("<x>");
    }
    for _ in 0..depth {
        xml.push_str("</x>");
    }
    xml.push_str("</link></robot>");
    let handle = std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(move || Robot::from_strs("deep", &xml, TOML).map(|_| ()))
        .unwrap();
    let result = handle.join().expect("the loader must not crash the thread");
    let e = result.unwrap_err();
    assert!(matches!(e, RobotError::TooLarge(_)), "{e}");
    assert!(e.to_string().contains("nested deeper"), "{e}");
}

#[test]
fn too_many_nodes_and_too_many_bytes_are_rejected() {
    let mut xml = String::from("<robot name=\"wide\">");
    for i in 0..210_000 {
        xml.push_str(&format!("<l{}/>", i % 10));
    }
    xml.push_str("</robot>");
    assert!(err(&xml, TOML).contains("XML nodes"), "{}", err(&xml, TOML));
    let big = format!("<robot name=\"big\"><!--{}--></robot>", "x".repeat(5 << 20));
    assert!(err(&big, TOML).contains("bytes"));
}

#[test]
fn entities_and_dtds_are_rejected() {
    let xml =
        "<?xml version=\"1.0\"?><!DOCTYPE r [<!ENTITY a \"aaaa\">]><robot name=\"r\">&a;</robot>";
    let e = err(xml, TOML);
    assert!(e.contains("not well-formed") || e.contains("DTD"), "{e}");
}

#[test]
fn malformed_xml_is_reported() {
    let e = err("<robot name=\"r\"><link name=\"a\"></robot>", TOML);
    assert!(e.contains("not well-formed"), "{e}");
}

#[test]
fn missing_limit_names_the_joint() {
    let urdf = URDF.replacen(
        "<limit lower=\"-2.50454747661\" upper=\"0.759218224618\" effort=\"300\" velocity=\"3.14159265359\"/>",
        "",
        1,
    );
    let e = err(&urdf, TOML);
    assert!(e.contains("yumi_joint_2_l") && e.contains("<limit>"), "{e}");
    let urdf = URDF.replacen(
        "lower=\"-1.6\" upper=\"0\" effort=\"1\" velocity=\"1\"",
        "lower=\"-1.6\" effort=\"1\" velocity=\"1\"",
        1,
    );
    let e = err(&urdf, TOML);
    assert!(e.contains("joint 'link1'") && e.contains("'upper'"), "{e}");
}

#[test]
fn missing_links_and_joints_are_named() {
    let urdf = URDF.replacen(
        "<child link=\"yumi_link_3_l\"/>",
        "<child link=\"no_such_link\"/>",
        1,
    );
    let e = err(&urdf, TOML);
    assert!(
        e.contains("yumi_joint_7_l") && e.contains("no_such_link"),
        "{e}"
    );
    let toml = TOML.replacen("\"yumi_joint_5_l\"", "\"yumi_joint_9_l\"", 1);
    let e = err(URDF, &toml);
    assert!(
        e.contains("arms.left.joints[5]") && e.contains("yumi_joint_9_l"),
        "{e}"
    );
    let toml = TOML.replacen(
        "wrist_link = \"yumi_link_7_r\"",
        "wrist_link = \"hand_r\"",
        1,
    );
    let e = err(URDF, &toml);
    assert!(
        e.contains("arms.right.wrist_link") && e.contains("hand_r"),
        "{e}"
    );
    let urdf = URDF.replacen("<mimic joint=\"link1\"", "<mimic joint=\"link99\"", 1);
    let e = err(&urdf, TOML);
    assert!(e.contains("link11") && e.contains("link99"), "{e}");
}

#[test]
fn kinematic_loops_are_named() {
    // A second parent for a link.
    let extra = "<joint name=\"loop_joint\" type=\"fixed\"><parent link=\"yumi_link_7_l\"/><child link=\"yumi_link_3_l\"/></joint></robot>";
    let urdf = URDF.replacen("</robot>", extra, 1);
    let e = err(&urdf, TOML);
    assert!(e.contains("loop_joint") && e.contains("loop"), "{e}");
    // A closed cycle not attached to the root: a -> b -> a.
    let cyc = "<link name=\"ca\"/><link name=\"cb\"/>\
        <joint name=\"c1\" type=\"fixed\"><parent link=\"ca\"/><child link=\"cb\"/></joint>\
        <joint name=\"c2\" type=\"fixed\"><parent link=\"cb\"/><child link=\"ca\"/></joint></robot>";
    let urdf = URDF.replacen("</robot>", cyc, 1);
    let e = err(&urdf, TOML);
    assert!(
        e.contains("loop") && (e.contains("'c1'") || e.contains("'c2'")),
        "{e}"
    );
}

#[test]
fn meshes_and_package_paths_are_not_resolved() {
    let urdf = URDF.replacen(
        "<geometry><box size=\"0.34 0.4 0.2\"/></geometry>",
        "<geometry><mesh filename=\"package://yumi_description/meshes/body.stl\"/></geometry>",
        1,
    );
    let e = match Robot::from_strs("test", &urdf, TOML) {
        Ok(_) => panic!("loading without mesh files should fail"),
        Err(e) => e.to_string(),
    };
    assert!(e.contains("yumi_body") && e.contains("mesh"), "{e}");
}

#[test]
fn malformed_config_is_reported() {
    let e = err(URDF, "this is = = not toml");
    assert!(e.contains("TOML"), "{e}");
    let e = err(
        URDF,
        &TOML.replacen("hand_length = 0.2", "hand_length = -1.0", 1),
    );
    assert!(e.contains("hand_length"), "{e}");
    let e = err(
        URDF,
        &TOML.replacen(
            "home = [-1.5, -1.5, 1.5, 0.0, 0.0, 0.0, 0.0]",
            "home = [-1.5, -1.5]",
            1,
        ),
    );
    assert!(e.contains("arms.left.home"), "{e}");
    let e = err(
        URDF,
        &TOML.replacen(
            "home = [-1.5, -1.5, 1.5, 0.0, 0.0, 0.0, 0.0]",
            "home = [-9.5, -1.5, 1.5, 0.0, 0.0, 0.0, 0.0]",
            1,
        ),
    );
    assert!(e.contains("yumi_joint_1_l") && e.contains("outside"), "{e}");
    let e = err(
        URDF,
        &TOML.replacen(
            "[placement]",
            "never_collide = [[\"yumi_body\", \"nowhere\"]]\n[placement]",
            1,
        ),
    );
    assert!(
        e.contains("never_collide[0]") && e.contains("nowhere"),
        "{e}"
    );
    let e = err(
        URDF,
        &TOML.replacen("name = ", "colour = \"red\"\nname = ", 1),
    );
    assert!(e.contains("colour"), "{e}");
}

#[test]
fn an_unconfigured_movable_joint_is_an_error() {
    let urdf = URDF.replacen(
        "<mimic joint=\"link1\" multiplier=\"1.06\" offset=\"0\"/>",
        "",
        1,
    );
    let e = err(&urdf, TOML);
    assert!(e.contains("joint 'link11'") && e.contains("neither"), "{e}");
    // ... unless the configuration couples it.
    let toml = TOML.replacen(
        "closed = [-1.6, -1.6, -1.6, -1.6, 0.4, -1.0]\n",
        "closed = [-1.6, -1.6, -1.6, -1.6, 0.4, -1.0]\ncouplings = [{ joint = \"link11\", follows = \"link1\", multiplier = 1.06 }]\n",
        1,
    );
    let r = load("t", &urdf, &toml).unwrap();
    let vals = r.urdf_joint_values(
        &r.home()
            .iter()
            .enumerate()
            .map(|(i, _)| if i == 17 { -1.0 } else { 0.0 })
            .collect::<Vec<_>>(),
    );
    let v = vals.iter().find(|(n, _)| n == "link11").unwrap().1;
    assert!((v + 1.06).abs() < 1e-15, "{v}");
}
