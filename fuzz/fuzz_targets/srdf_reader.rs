//! Fuzz the SRDF reader (`robot::acm::parse_srdf`, the `<disable_collisions>` pairs): any text
//! must give the pairs or an error, never a panic; what was read writes back to an SRDF that reads
//! to the same pairs.
#![no_main]

use libfuzzer_sys::fuzz_target;
use signmotion_core::robot::acm::{parse_srdf, write_srdf};

fuzz_target!(|data: &[u8]| {
    let Ok(xml) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(pairs) = parse_srdf(xml) else {
        return;
    };
    let written = write_srdf("fuzz", &pairs, "written back");
    assert_eq!(parse_srdf(&written).as_ref(), Ok(&pairs), "{written}");
});
