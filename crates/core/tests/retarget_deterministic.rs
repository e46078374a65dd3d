//! The same input gives the same output, bit for bit (issue 3), for every method: two runs of the
//! one entry point serialise to identical documents once the wall-clock timings are set aside.

use signmotion_core::demo::Demonstration;
use signmotion_core::retarget::{retarget, Method, NoObserver, Options};
use signmotion_core::robot::Robot;

fn sign(text: &str) -> Demonstration {
    let sign: serde_json::Value = serde_json::from_str(text).unwrap();
    serde_json::from_value(sign["demonstration"].clone()).unwrap()
}

/// The result document without `timings_ms` (wall-clock times are the one thing allowed to differ).
fn document(robot: &Robot, demo: &Demonstration, method: Method) -> String {
    let options = Options {
        method,
        points: 30,
        ..Options::default()
    };
    let out = retarget(robot, demo, &options, &mut NoObserver).unwrap();
    let mut v = serde_json::to_value(&out).unwrap();
    let obj = v.as_object_mut().unwrap();
    assert!(
        obj.remove("timings_ms").is_some(),
        "the document has timings_ms"
    );
    serde_json::to_string(&v).unwrap()
}

#[test]
fn the_same_input_gives_the_same_output_bit_for_bit() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    // A two-handed sign whose hands come close (collision avoidance at work) and a one-handed one.
    for text in [
        include_str!("../../../assets/signs/together.json"),
        include_str!("../../../assets/signs/hello.json"),
    ] {
        let demo = sign(text);
        for method in [
            Method::Dmp,
            Method::PureIk,
            Method::PositionScaling,
            Method::Affine,
        ] {
            let a = document(&robot, &demo, method);
            let b = document(&robot, &demo, method);
            assert!(
                a == b,
                "{method:?} on {}: two runs differ",
                demo.name.as_deref().unwrap_or("?")
            );
        }
    }
}
