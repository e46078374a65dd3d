//! Derive the built-in robot's hand geometry from the Inspire hand link meshes in
//! `shared/reference` (read in place): per link, the convex hulls of the surface within the cells
//! of a grid (`signmotion_core::robot::fit::surface_cells`), written as binary STL into
//! `assets/robots/yumi-inspire/meshes/inspire_hand_hulls/{left,right}/`.
//!
//!     cargo run --release -p signmotion-core --example derive_hand_hulls -- ../shared [cell_m]
//!
//! Every point of a link's surface lies in one of its cells' hulls, so the result encloses the
//! mesh: a conservative stand-in for the hand's shape, off its surface by at most a cell (5 mm by
//! default). One convex hull per link (or a median-split decomposition) was tried first and was too
//! loose: the thumb's proximal link sits in a notch of the palm, and their hulls intersect at the
//! home pose although the meshes do not.

use signmotion_core::robot::fit::surface_cells;
use signmotion_core::robot::mesh::read_stl;
use std::path::PathBuf;

fn main() {
    let mut args = std::env::args().skip(1);
    let shared = PathBuf::from(args.next().unwrap_or_else(|| "../shared".into()));
    let cell: f64 = args
        .next()
        .map_or(0.005, |c| c.parse().expect("cell size in metres"));
    let src = shared.join("reference/meshes/inspire_hand_description/meshes");
    let dst = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/robots/yumi-inspire/meshes/inspire_hand_hulls");
    for side in ["left", "right"] {
        let dir = src.join(side);
        let mut entries: Vec<_> = std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("reading {}: {e}", dir.display()))
            .map(|e| e.unwrap().path())
            .collect();
        entries.sort();
        for p in entries {
            let m = read_stl(&std::fs::read(&p).unwrap(), &p.display().to_string()).unwrap();
            let name = p.file_stem().unwrap().to_str().unwrap().to_string() + ".stl";
            let cells = surface_cells(&m, cell);
            let out = dst.join(side).join(&name);
            std::fs::create_dir_all(out.parent().unwrap()).unwrap();
            std::fs::write(&out, cells.to_binary_stl()).unwrap();
            println!(
                "{side}/{name}: {} triangles -> {} triangles in the cells' hulls",
                m.triangles.len(),
                cells.triangles.len()
            );
        }
    }
}
