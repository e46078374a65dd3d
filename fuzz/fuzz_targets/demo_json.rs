//! Fuzz the native demonstration JSON as `POST /v1/demonstrations` reads it: the body parsed
//! into a `Demonstration` with serde_json and serde_path_to_error (as the service's
//! `error::parse_json` does, trailing characters refused), then `validate::validate` with the
//! default limits; and the core's own `validate::parse_json` (the command line's reader). Any body
//! must give a demonstration or an error, never a panic; a validated demonstration validates to
//! itself (the validation is idempotent) and survives a JSON round trip.
#![no_main]

use libfuzzer_sys::fuzz_target;
use signmotion_core::demo::validate::{parse_json, validate, ValidationLimits};
use signmotion_core::demo::Demonstration;

fn parse_like_the_api(bytes: &[u8]) -> Option<Demonstration> {
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let demo: Demonstration = serde_path_to_error::deserialize(&mut de).ok()?;
    de.end().ok()?;
    Some(demo)
}

fuzz_target!(|data: &[u8]| {
    let api = parse_like_the_api(data);
    if let Ok(text) = std::str::from_utf8(data) {
        let core = parse_json(text);
        // Both readers accept the same documents (the API reads bytes, the core text).
        assert_eq!(api.is_some(), core.is_ok(), "{core:?}");
        if let Err(e) = &core {
            assert!(!e.path.is_empty());
        }
    }
    let Some(demo) = api else {
        return;
    };
    let limits = ValidationLimits::default();
    let Ok(valid) = validate(&demo, &limits) else {
        return;
    };
    for f in &valid.frames {
        assert!(f.t.is_finite());
        for a in [&f.left, &f.right] {
            assert!(a.wrist.iter().chain(&a.elbow).all(|v| v.is_finite()));
            let n: f64 = a.wrist_quat.iter().map(|v| v * v).sum::<f64>().sqrt();
            assert!((n - 1.0).abs() < 1e-9, "quaternion norm {n}");
        }
    }
    let again = validate(&valid, &limits).expect("a validated demonstration validates");
    assert_eq!(again, valid, "validation is not idempotent");
    let json = serde_json::to_string(&valid).expect("serialises");
    let back = parse_json(&json).expect("its own JSON parses");
    assert_eq!(back, valid, "the JSON round trip changes the demonstration");
});
