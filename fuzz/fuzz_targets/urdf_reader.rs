//! Fuzz the URDF reader (`robot::urdf::parse`: the bounded roxmltree pre-check, urdf-rs, the
//! kinematic tree): any text must give a tree or an error naming the element, never a panic, a
//! stack overflow or a hang.
#![no_main]

use libfuzzer_sys::fuzz_target;
use signmotion_core::robot::urdf;

fuzz_target!(|data: &[u8]| {
    let Ok(xml) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(tree) = urdf::parse(xml) else {
        return;
    };
    // Links in topological order: the root first, every joint's parent before its child.
    assert!(!tree.links.is_empty());
    assert!(tree.links[0].parent_joint.is_none());
    for j in &tree.joints {
        assert!(j.parent < tree.links.len() && j.child < tree.links.len());
        assert!(j.parent < j.child, "joint '{}' out of order", j.name);
        assert!(!(j.lower > j.upper));
        assert!((j.axis.norm() - 1.0).abs() < 1e-9);
    }
    for l in &tree.links[1..] {
        assert!(l.parent_joint.is_some_and(|j| j < tree.joints.len()));
    }
});
