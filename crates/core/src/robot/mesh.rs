//! Triangle meshes of the links: reading STL (binary and ASCII, through `stl_io`), resolving the
//! URDF's `package://NAME/...` file names, and the per-link mesh in the link frame (the URDF
//! `<collision><origin>` and `scale` applied).
//!
//! The robot model never touches the file system by itself: a [`MeshSource`] hands it the bytes of
//! a mesh file name. [`PackagePaths`] reads files (for robots given on the command line);
//! [`EmbeddedMeshes`] serves meshes compiled into the binary (the built-in robots).

use super::error::RobotError;
use nalgebra::{Isometry3, Point3, Vector3};
use std::borrow::Cow;
use std::path::{Path, PathBuf};

/// Largest mesh file accepted (bytes). YuMi's detailed meshes are about 4 MB.
pub const MAX_MESH_BYTES: usize = 64 << 20;
/// Most triangles accepted in one mesh file.
pub const MAX_TRIANGLES: usize = 1_000_000;
/// Largest coordinate (m) of a mesh vertex in its link's frame, after the URDF's scale and origin.
pub const MAX_LINK_EXTENT: f64 = 1000.0;

/// A triangle mesh in its link's frame.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LinkMesh {
    pub vertices: Vec<Point3<f64>>,
    pub triangles: Vec<[u32; 3]>,
}

impl LinkMesh {
    /// Append `other` (its indices shifted).
    pub fn append(&mut self, other: &LinkMesh) {
        let base = self.vertices.len() as u32;
        self.vertices.extend_from_slice(&other.vertices);
        self.triangles.extend(
            other
                .triangles
                .iter()
                .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
        );
    }

    /// The mesh with every vertex mapped by `pose` after scaling by `scale`.
    pub fn transformed(&self, pose: &Isometry3<f64>, scale: &Vector3<f64>) -> LinkMesh {
        LinkMesh {
            vertices: self
                .vertices
                .iter()
                .map(|v| pose * Point3::from(v.coords.component_mul(scale)))
                .collect(),
            triangles: self.triangles.clone(),
        }
    }

    /// The mesh as binary STL (f32 coordinates, normals from the vertex order).
    pub fn to_binary_stl(&self) -> Vec<u8> {
        let mut b = Vec::with_capacity(84 + 50 * self.triangles.len());
        let mut header = [0u8; 80];
        let h = b"signmotion binary STL";
        header[..h.len()].copy_from_slice(h);
        b.extend_from_slice(&header);
        b.extend_from_slice(&(self.triangles.len() as u32).to_le_bytes());
        for t in &self.triangles {
            let [a, p, c] = t.map(|i| self.vertices[i as usize]);
            let n = (p - a)
                .cross(&(c - a))
                .try_normalize(1e-30)
                .unwrap_or_default();
            for x in n
                .iter()
                .chain(a.coords.iter())
                .chain(p.coords.iter())
                .chain(c.coords.iter())
            {
                b.extend_from_slice(&(*x as f32).to_le_bytes());
            }
            b.extend_from_slice(&[0, 0]);
        }
        b
    }

    /// The mesh's triangles cut into consecutive runs each closed (every edge used by exactly two
    /// of its triangles), if they all are: the parts a convex decomposition or a mesh of several
    /// bodies is written as. None if a run stays open or an edge is used more than twice.
    pub fn closed_runs(&self) -> Option<Vec<std::ops::Range<usize>>> {
        use std::collections::HashMap;
        let mut parts = Vec::new();
        let mut open: HashMap<(u32, u32), i32> = HashMap::new();
        let mut start = 0;
        for (k, t) in self.triangles.iter().enumerate() {
            for e in 0..3 {
                let (a, b) = (t[e], t[(e + 1) % 3]);
                let key = (a.min(b), a.max(b));
                let c = open.entry(key).or_insert(0);
                *c += 1;
                match *c {
                    2 => {
                        open.remove(&key);
                    }
                    1 => {}
                    _ => return None,
                }
            }
            if open.is_empty() {
                parts.push(start..k + 1);
                start = k + 1;
            }
        }
        open.is_empty().then_some(parts)
    }

    /// The mesh as a sequence of closed convex parts, if it is one (as convex decompositions
    /// such as the built-in hands' cell hulls, or V-HACD's output, are written): its triangles
    /// cut into consecutive runs, each closed (every edge used by exactly two of its triangles)
    /// and convex (its convex hull's volume exceeds its own by at most `rel_tol` of it). Each part
    /// is given as its range of triangles. None if any run fails either test, or the mesh is a
    /// single part.
    pub fn convex_parts(&self, rel_tol: f64) -> Option<Vec<std::ops::Range<usize>>> {
        let parts = self.closed_runs()?;
        if parts.len() < 2 {
            return None;
        }
        for r in &parts {
            let part = self.part(r.clone());
            let Ok((vertices, triangles)) =
                parry3d_f64::transformation::try_convex_hull(&part.vertices)
            else {
                // A flat part is convex only as one triangle (or a collapsed one), both sides.
                if part.vertices.len() <= 3 {
                    continue;
                }
                return None;
            };
            let hull = LinkMesh {
                vertices,
                triangles,
            }
            .volume();
            if hull - part.volume() > rel_tol * hull {
                return None;
            }
        }
        Some(parts)
    }

    /// The triangles in `range`, with just the vertices they use.
    pub fn part(&self, range: std::ops::Range<usize>) -> LinkMesh {
        let mut map = std::collections::HashMap::new();
        let mut vertices = Vec::new();
        let triangles = self.triangles[range]
            .iter()
            .map(|t| {
                t.map(|i| {
                    *map.entry(i).or_insert_with(|| {
                        vertices.push(self.vertices[i as usize]);
                        vertices.len() as u32 - 1
                    })
                })
            })
            .collect();
        LinkMesh {
            vertices,
            triangles,
        }
    }

    /// Volume enclosed by a closed, consistently oriented mesh (divergence theorem); the absolute
    /// value, so either orientation gives the same figure.
    pub fn volume(&self) -> f64 {
        let mut v = 0.0;
        for t in &self.triangles {
            let [a, b, c] = t.map(|i| self.vertices[i as usize].coords);
            v += a.dot(&b.cross(&c));
        }
        (v / 6.0).abs()
    }
}

/// Read an STL file (binary or ASCII). `what` names it in errors.
pub fn read_stl(bytes: &[u8], what: &str) -> Result<LinkMesh, RobotError> {
    let bad = |m: String| RobotError::Mesh {
        file: what.to_string(),
        message: m,
    };
    if bytes.len() > MAX_MESH_BYTES {
        return Err(bad(format!(
            "{} bytes, more than the {MAX_MESH_BYTES} allowed",
            bytes.len()
        )));
    }
    // A binary STL says how many triangles it has; refuse absurd counts before allocating.
    let ascii = bytes.trim_ascii_start().starts_with(b"solid")
        && bytes.len() >= 84
        && 84 + 50 * u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize
            != bytes.len();
    if !ascii && bytes.len() >= 84 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if n > MAX_TRIANGLES {
            return Err(bad(format!(
                "declares {n} triangles, more than the {MAX_TRIANGLES} allowed"
            )));
        }
        if 84 + 50 * n != bytes.len() {
            return Err(bad(format!(
                "binary STL declares {n} triangles ({} bytes) but has {} bytes",
                84 + 50 * n,
                bytes.len()
            )));
        }
    }
    // stl_io takes any file whose first line starts with "solid " for ASCII, and exporters write
    // "solid <name>" into binary headers too: a binary file (its size matches its count) is
    // handed over with that word changed, so it is read as the binary it is.
    let renamed;
    let bytes = if !ascii && bytes.len() >= 84 && bytes.starts_with(b"solid") {
        let mut b = bytes.to_vec();
        b[..5].copy_from_slice(b"SOLID");
        renamed = b;
        &renamed[..]
    } else {
        bytes
    };
    let mut cur = std::io::Cursor::new(bytes);
    let m = stl_io::read_stl(&mut cur).map_err(|e| bad(format!("not a readable STL: {e}")))?;
    if m.faces.is_empty() {
        return Err(bad("has no triangles".into()));
    }
    if m.faces.len() > MAX_TRIANGLES {
        return Err(bad(format!(
            "has {} triangles, more than the {MAX_TRIANGLES} allowed",
            m.faces.len()
        )));
    }
    let mut vertices = Vec::with_capacity(m.vertices.len());
    for (i, v) in m.vertices.iter().enumerate() {
        let p = Point3::new(v[0] as f64, v[1] as f64, v[2] as f64);
        if !p.coords.iter().all(|x| x.is_finite()) {
            return Err(bad(format!("vertex {i} is not finite")));
        }
        vertices.push(p);
    }
    let triangles = m
        .faces
        .iter()
        .map(|f| f.vertices.map(|i| i as u32))
        .collect();
    Ok(LinkMesh {
        vertices,
        triangles,
    })
}

/// Where the bytes of a mesh file name (as the URDF writes it) come from.
pub trait MeshSource {
    /// The file's bytes, or why it cannot be had (the message names what was looked for).
    fn read(&self, filename: &str) -> Result<Cow<'_, [u8]>, String>;
}

/// No meshes at all (a URDF described by primitives only).
pub struct NoMeshes;

impl MeshSource for NoMeshes {
    fn read(&self, filename: &str) -> Result<Cow<'_, [u8]>, String> {
        Err(format!(
            "'{filename}': this robot was loaded without mesh files (give the package paths)"
        ))
    }
}

/// Meshes compiled into the binary: (file name as the URDF writes it, bytes).
pub struct EmbeddedMeshes(pub &'static [(&'static str, &'static [u8])]);

impl MeshSource for EmbeddedMeshes {
    fn read(&self, filename: &str) -> Result<Cow<'_, [u8]>, String> {
        self.0
            .iter()
            .find(|(n, _)| *n == filename)
            .map(|(_, b)| Cow::Borrowed(*b))
            .ok_or_else(|| format!("'{filename}' is not among the built-in meshes"))
    }
}

/// Mesh files on disk: `package://NAME/rest` is looked up as `DIR/rest` for an explicit
/// `NAME=DIR`, else as `ROOT/NAME/rest` for each package root in order; `file://PATH` and plain
/// paths are read as they are, relative ones against the URDF's directory.
#[derive(Debug, Clone, Default)]
pub struct PackagePaths {
    /// The URDF's directory (for relative file names).
    pub base_dir: Option<PathBuf>,
    /// `NAME=DIR` pairs.
    pub packages: Vec<(String, PathBuf)>,
    /// Directories holding package directories.
    pub roots: Vec<PathBuf>,
}

impl PackagePaths {
    /// The candidate paths of a file name, in the order they are tried.
    pub fn candidates(&self, filename: &str) -> Vec<PathBuf> {
        if let Some(rest) = filename.strip_prefix("package://") {
            let (name, tail) = rest.split_once('/').unwrap_or((rest, ""));
            let mut out: Vec<PathBuf> = self
                .packages
                .iter()
                .filter(|(n, _)| n == name)
                .map(|(_, d)| d.join(tail))
                .collect();
            out.extend(self.roots.iter().map(|r| r.join(name).join(tail)));
            return out;
        }
        let path = filename.strip_prefix("file://").unwrap_or(filename);
        let p = Path::new(path);
        if p.is_absolute() {
            vec![p.to_path_buf()]
        } else {
            vec![self
                .base_dir
                .clone()
                .unwrap_or_else(|| PathBuf::from("."))
                .join(p)]
        }
    }
}

impl MeshSource for PackagePaths {
    fn read(&self, filename: &str) -> Result<Cow<'_, [u8]>, String> {
        let cands = self.candidates(filename);
        for c in &cands {
            if let Ok(meta) = std::fs::metadata(c) {
                if meta.len() as usize > MAX_MESH_BYTES {
                    return Err(format!(
                        "'{}' has {} bytes, more than the {MAX_MESH_BYTES} allowed",
                        c.display(),
                        meta.len()
                    ));
                }
                return std::fs::read(c)
                    .map(Cow::Owned)
                    .map_err(|e| format!("reading '{}': {e}", c.display()));
            }
        }
        if cands.is_empty() {
            return Err(format!(
                "'{filename}': no package path is configured for its package (give NAME=DIR or a package root)"
            ));
        }
        Err(format!(
            "'{filename}' was not found (looked for {})",
            cands
                .iter()
                .map(|c| c.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ))
    }
}

/// A mesh file named by a URDF `<collision>` element, not yet read.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshRef {
    /// The file name as written (`package://...`).
    pub filename: String,
    /// `<mesh scale>` (1, 1, 1 when absent).
    pub scale: Vector3<f64>,
    /// `<collision><origin>`: mesh frame to link frame.
    pub pose: Isometry3<f64>,
}

/// Read and merge the meshes of one link (link frame).
pub(crate) fn load_link_mesh(
    link: &str,
    refs: &[MeshRef],
    source: &dyn MeshSource,
) -> Result<LinkMesh, RobotError> {
    let mut out = LinkMesh::default();
    for r in refs {
        let bytes = source.read(&r.filename).map_err(|m| RobotError::Mesh {
            file: r.filename.clone(),
            message: format!("link '{link}': {m}"),
        })?;
        let m = read_stl(&bytes, &r.filename)?.transformed(&r.pose, &r.scale);
        // The fit's covariance and the collision checks square these coordinates: an absurd scale
        // (or an origin) must not carry them to infinity.
        if let Some((i, v)) = m
            .vertices
            .iter()
            .enumerate()
            .find(|(_, v)| !v.coords.iter().all(|x| x.abs() <= MAX_LINK_EXTENT))
        {
            return Err(RobotError::Mesh {
                file: r.filename.clone(),
                message: format!(
                    "link '{link}': vertex {i} is at ({}, {}, {}) m in the link frame (scale and \
                     origin applied), beyond the {MAX_LINK_EXTENT} m allowed",
                    v.x, v.y, v.z
                ),
            });
        }
        out.append(&m);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn binary_stl(tris: &[[[f32; 3]; 3]]) -> Vec<u8> {
        let mut b = vec![0u8; 80];
        b.extend_from_slice(&(tris.len() as u32).to_le_bytes());
        for t in tris {
            b.extend_from_slice(&[0u8; 12]);
            for v in t {
                for x in v {
                    b.extend_from_slice(&x.to_le_bytes());
                }
            }
            b.extend_from_slice(&[0u8; 2]);
        }
        b
    }

    const TET: [[[f32; 3]; 3]; 4] = [
        [[0., 0., 0.], [0., 1., 0.], [1., 0., 0.]],
        [[0., 0., 0.], [1., 0., 0.], [0., 0., 1.]],
        [[0., 0., 0.], [0., 0., 1.], [0., 1., 0.]],
        [[1., 0., 0.], [0., 1., 0.], [0., 0., 1.]],
    ];

    #[test]
    fn binary_and_ascii_stl_give_the_same_mesh() {
        let bin = read_stl(&binary_stl(&TET), "tet.stl").unwrap();
        let mut ascii = String::from("solid tet\n");
        for t in TET {
            ascii.push_str(" facet normal 0 0 0\n  outer loop\n");
            for v in t {
                ascii.push_str(&format!("   vertex {} {} {}\n", v[0], v[1], v[2]));
            }
            ascii.push_str("  endloop\n endfacet\n");
        }
        ascii.push_str("endsolid tet\n");
        let asc = read_stl(ascii.as_bytes(), "tet.stl").unwrap();
        assert_eq!(bin.triangles.len(), 4);
        assert_eq!(asc.triangles.len(), 4);
        assert!((bin.volume() - 1.0 / 6.0).abs() < 1e-12);
        assert!((asc.volume() - 1.0 / 6.0).abs() < 1e-12);
    }

    /// Guards the reading of convex decompositions: consecutive closed convex parts are found as
    /// such; a closed part that is not convex, an open run, or a single part is not one.
    #[test]
    fn convex_parts_are_found_only_in_unions_of_closed_convex_parts() {
        let tet = |dx: f32, apex: f32| -> Vec<[[f32; 3]; 3]> {
            TET.iter()
                .map(|t| {
                    t.map(|v| {
                        // The apex (0, 0, 1) moved to height `apex`.
                        let z = if v[2] > 0.0 { apex } else { 0.0 };
                        [v[0] + dx, v[1], z]
                    })
                })
                .collect()
        };
        let two = [tet(0.0, 1.0), tet(3.0, 1.0)].concat();
        let m = read_stl(&binary_stl(&two), "two.stl").unwrap();
        assert_eq!(m.convex_parts(1e-3), Some(vec![0..4, 4..8]));
        // One tetrahedron alone is a single part: nothing to split.
        let one = read_stl(&binary_stl(&TET), "one.stl").unwrap();
        assert_eq!(one.convex_parts(1e-3), None);
        // A closed but concave part: two tetrahedra glued along a face, the second's apex
        // pushed in (a dent).
        let mut dented = tet(0.0, 1.0);
        dented.pop();
        let far = [[1.0f32, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let dent = [0.2f32, 0.2, 0.2];
        for e in 0..3 {
            dented.push([far[(e + 1) % 3], far[e], dent]);
        }
        let concave = [dented, tet(3.0, 1.0)].concat();
        let m = read_stl(&binary_stl(&concave), "dent.stl").unwrap();
        assert_eq!(m.convex_parts(1e-3), None);
        // An open run (a triangle missing) is no part.
        let open = [tet(0.0, 1.0), tet(3.0, 1.0)[..3].to_vec()].concat();
        let m = read_stl(&binary_stl(&open), "open.stl").unwrap();
        assert_eq!(m.convex_parts(1e-3), None);
    }

    #[test]
    fn truncated_binary_stl_is_refused_with_its_sizes() {
        let mut b = binary_stl(&TET);
        b.truncate(b.len() - 10);
        let e = read_stl(&b, "cut.stl").unwrap_err().to_string();
        assert!(
            e.contains("cut.stl") && e.contains("declares 4 triangles"),
            "{e}"
        );
    }

    #[test]
    fn package_urls_resolve_against_named_packages_then_roots() {
        let p = PackagePaths {
            base_dir: Some("/u".into()),
            packages: vec![("a".into(), "/pa".into())],
            roots: vec!["/r".into()],
        };
        assert_eq!(
            p.candidates("package://a/m/x.stl"),
            vec![PathBuf::from("/pa/m/x.stl"), PathBuf::from("/r/a/m/x.stl")]
        );
        assert_eq!(p.candidates("m.stl"), vec![PathBuf::from("/u/m.stl")]);
        assert_eq!(
            p.candidates("file:///abs/m.stl"),
            vec![PathBuf::from("/abs/m.stl")]
        );
    }
}
