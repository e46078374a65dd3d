//! Mesh simplification for display: vertex clustering (Rossignac and Borrel, 1993).
//!
//! Space is cut into cubes of side `cell` anchored at the origin of the mesh's frame; every
//! occupied cube keeps one vertex, the mean of the vertices in it, and every triangle is re-indexed
//! onto those. Triangles whose corners fall into fewer than three cubes degenerate and are dropped,
//! as are the copies of a triangle that two faces collapsed onto (either winding). The result is
//! for drawing only: it may be non-manifold, and thin parts narrower than a cell may vanish. No
//! vertex moves further than one cell diagonal (`cell * sqrt(3)`), since the mean of points in a
//! cube stays in that cube.

use super::mesh::LinkMesh;
use nalgebra::{Point3, Vector3};
use std::collections::{HashMap, HashSet};

/// `mesh` simplified by vertex clustering on a grid of cubes of side `cell` (metres, > 0). Output
/// vertices are in order of their cube's first vertex in `mesh`; unreferenced ones are dropped.
pub fn cluster_vertices(mesh: &LinkMesh, cell: f64) -> LinkMesh {
    assert!(
        cell.is_finite() && cell > 0.0,
        "cluster_vertices: the cell size must be positive, got {cell}"
    );
    // Each input vertex's cluster (its cube), with the cubes' coordinate sums and counts.
    let mut cube_of: HashMap<[i64; 3], u32> = HashMap::new();
    let mut sums: Vec<Vector3<f64>> = Vec::new();
    let mut counts: Vec<u32> = Vec::new();
    let cluster: Vec<u32> = mesh
        .vertices
        .iter()
        .map(|v| {
            let key = [0, 1, 2].map(|k| (v[k] / cell).floor() as i64);
            let c = *cube_of.entry(key).or_insert_with(|| {
                sums.push(Vector3::zeros());
                counts.push(0);
                (sums.len() - 1) as u32
            });
            sums[c as usize] += v.coords;
            counts[c as usize] += 1;
            c
        })
        .collect();

    // Triangles on the clusters: drop the degenerate ones and repeats of a corner set.
    let mut seen: HashSet<[u32; 3]> = HashSet::new();
    let mut tris: Vec<[u32; 3]> = Vec::new();
    for t in &mesh.triangles {
        let c = t.map(|i| cluster[i as usize]);
        if c[0] == c[1] || c[1] == c[2] || c[0] == c[2] {
            continue;
        }
        let mut key = c;
        key.sort_unstable();
        if seen.insert(key) {
            tris.push(c);
        }
    }

    // Keep the clusters the triangles use, renumbered in cluster order.
    let mut used = vec![false; sums.len()];
    for t in &tris {
        for &c in t {
            used[c as usize] = true;
        }
    }
    let mut new_index = vec![u32::MAX; sums.len()];
    let mut vertices = Vec::new();
    for c in 0..sums.len() {
        if used[c] {
            new_index[c] = vertices.len() as u32;
            vertices.push(Point3::from(sums[c] / counts[c] as f64));
        }
    }
    LinkMesh {
        vertices,
        triangles: tris
            .iter()
            .map(|t| t.map(|c| new_index[c as usize]))
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The box [0, sx] x [0, sy] x [0, sz], each face a grid of `n` x `n` quads (two triangles
    /// each), outward winding, vertices shared within a face and duplicated along the edges (as in
    /// an STL file read face by face).
    fn subdivided_box(s: [f64; 3], n: usize) -> LinkMesh {
        let mut m = LinkMesh::default();
        // Per face: the fixed axis, its side (0 or 1) and the two axes spanning it, ordered so
        // that u x v points outwards.
        for (axis, side) in [(0, 0), (0, 1), (1, 0), (1, 1), (2, 0), (2, 1)] {
            let (mut u, mut v) = ((axis + 1) % 3, (axis + 2) % 3);
            if side == 0 {
                std::mem::swap(&mut u, &mut v);
            }
            let base = m.vertices.len() as u32;
            for i in 0..=n {
                for j in 0..=n {
                    let mut p = Point3::origin();
                    p[axis] = side as f64 * s[axis];
                    p[u] = s[u] * i as f64 / n as f64;
                    p[v] = s[v] * j as f64 / n as f64;
                    m.vertices.push(p);
                }
            }
            let at = |i: usize, j: usize| base + (i * (n + 1) + j) as u32;
            for i in 0..n {
                for j in 0..n {
                    m.triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                    m.triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
                }
            }
        }
        m
    }

    fn bounds(m: &LinkMesh) -> (Vector3<f64>, Vector3<f64>) {
        let mut lo = Vector3::repeat(f64::INFINITY);
        let mut hi = Vector3::repeat(f64::NEG_INFINITY);
        for v in &m.vertices {
            lo = lo.inf(&v.coords);
            hi = hi.sup(&v.coords);
        }
        (lo, hi)
    }

    /// Every undirected edge is used by exactly two triangles (a closed surface).
    fn is_closed(m: &LinkMesh) -> bool {
        let mut edges: HashMap<(u32, u32), usize> = HashMap::new();
        for t in &m.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *edges.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        edges.values().all(|&n| n == 2)
    }

    #[test]
    fn simplify_reduces_triangles_and_moves_no_vertex_beyond_a_cell_diagonal() {
        // 0.1 x 0.06 x 0.04 m, faces of 20 x 20 quads: 4,800 triangles, 1 to 5 mm apart.
        let m = subdivided_box([0.1, 0.06, 0.04], 20);
        assert_eq!(m.triangles.len(), 4800);
        let cell = 0.008;
        let s = cluster_vertices(&m, cell);
        assert!(
            s.triangles.len() * 4 < m.triangles.len(),
            "{} of {} triangles kept",
            s.triangles.len(),
            m.triangles.len()
        );
        for v in &s.vertices {
            let nearest = m
                .vertices
                .iter()
                .map(|w| (v - w).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(nearest <= cell * 3f64.sqrt(), "{v} is {nearest} m away");
        }
        // Indices in range, no degenerate triangle, no vertex left unused.
        let mut used = vec![false; s.vertices.len()];
        for t in &s.triangles {
            assert!(t[0] != t[1] && t[1] != t[2] && t[0] != t[2], "{t:?}");
            for &i in t {
                used[i as usize] = true;
            }
        }
        assert!(used.iter().all(|&u| u));
    }

    #[test]
    fn simplify_keeps_a_coarse_box_a_box() {
        // The 12-triangle box with cells smaller than its sides: nothing to merge.
        let b = subdivided_box([0.1, 0.06, 0.04], 1);
        let s = cluster_vertices(&b, 0.004);
        assert_eq!(s.triangles.len(), 12);
        assert_eq!(s.vertices.len(), 8, "the duplicated corners are merged");
        assert!(is_closed(&s));
        assert!((s.volume() - b.volume()).abs() < 1e-15);

        // A finely subdivided box at coarse cells stays a closed box: its bounds move by less than
        // a cell, its volume by less than a cell's layer over its surface.
        let m = subdivided_box([0.1, 0.06, 0.04], 20);
        let cell = 0.012;
        let s = cluster_vertices(&m, cell);
        assert!(is_closed(&s), "the simplified box is closed");
        let ((lo0, hi0), (lo1, hi1)) = (bounds(&m), bounds(&s));
        assert!((lo1 - lo0).amax() < cell && (hi1 - hi0).amax() < cell);
        let area = 2.0 * (0.1 * 0.06 + 0.1 * 0.04 + 0.06 * 0.04);
        assert!(
            (s.volume() - m.volume()).abs() < area * cell,
            "volume {} against {}",
            s.volume(),
            m.volume()
        );
        assert!(s.triangles.len() < m.triangles.len() / 10);
    }

    #[test]
    fn simplify_drops_triangles_collapsing_into_a_cell() {
        // A tiny triangle inside one cell vanishes with its vertices; a large one stays as it is.
        let m = LinkMesh {
            vertices: vec![
                Point3::new(0.0511, 0.0511, 0.0),
                Point3::new(0.0512, 0.0511, 0.0),
                Point3::new(0.0511, 0.0512, 0.0),
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(0.1, 0.0, 0.0),
                Point3::new(0.0, 0.1, 0.0),
            ],
            triangles: vec![[0, 1, 2], [3, 4, 5]],
        };
        let s = cluster_vertices(&m, 0.004);
        assert_eq!(s.triangles, vec![[0, 1, 2]]);
        assert_eq!(s.vertices.len(), 3);
        assert!((s.vertices[1] - Point3::new(0.1, 0.0, 0.0)).norm() < 1e-15);
    }
}
