//! Fuzz the STL reader (`robot::mesh::read_stl`, binary and ASCII): any bytes must give a mesh or
//! an error naming the file, never a panic or an allocation beyond what the bytes hold; a mesh
//! read has finite vertices and triangles that index them; a well-formed binary STL (84 + 50 n
//! bytes, finite coordinates) is read, whatever its 80-byte header says.
#![no_main]

use libfuzzer_sys::fuzz_target;
use signmotion_core::robot::mesh::{read_stl, MAX_TRIANGLES};

/// The triangle count of a well-formed binary STL with finite vertices, if `data` is one.
fn well_formed_binary(data: &[u8]) -> Option<usize> {
    let n = u32::from_le_bytes(data.get(80..84)?.try_into().ok()?) as usize;
    if n == 0 || n > MAX_TRIANGLES || 84 + 50 * n != data.len() {
        return None;
    }
    let finite = data[84..].chunks(50).all(|t| {
        t[12..48]
            .chunks(4)
            .all(|b| f32::from_le_bytes(b.try_into().unwrap()).is_finite())
    });
    finite.then_some(n)
}

fuzz_target!(|data: &[u8]| {
    let read = read_stl(data, "fuzz.stl");
    if let Some(n) = well_formed_binary(data) {
        assert_eq!(
            read.as_ref().map(|m| m.triangles.len()),
            Ok(n),
            "a binary STL of {n} triangles"
        );
    }
    let Ok(m) = read else {
        return;
    };
    assert!(!m.triangles.is_empty());
    assert!(m
        .vertices
        .iter()
        .all(|p| p.coords.iter().all(|x| x.is_finite())));
    for t in &m.triangles {
        assert!(t.iter().all(|&i| (i as usize) < m.vertices.len()));
    }
    let _ = m.volume();
    let _ = m.closed_runs();
});
