//! The `.pose` binary format of the pose-format project (PyPI/npm `pose-format`).
//!
//! Layout, as the project's Python and JavaScript readers define it (all little-endian; a *string*
//! is a `u16` byte length followed by that many UTF-8 bytes):
//!
//! ```text
//! header  f32 version
//!         u16 width, u16 height, u16 depth
//!         u16 number of components, then per component:
//!             string name, string point format (e.g. "XYZC": the dimensions, then C = confidence)
//!             u16 points, u16 limbs, u16 colours
//!             points x string point name
//!             limbs  x (u16 from, u16 to)
//!             colours x (u16 r, u16 g, u16 b)
//! body v0.2 f32 fps, u32 frames, u16 people
//!           f32 data[frames][people][points][dims]     (dims = longest format - 1, all points)
//!           f32 confidence[frames][people][points]
//! body v0.1 u16 fps, u16 frames, u16 people, then the same two arrays; the frame count is inferred
//!           from the bytes left, as the Python reader does (the u16 field overflows, and the Python
//!           writer stores 0 there for clips of 65535 frames or more)
//! body v0.0 u16 fps, u16 frames, then per frame: u16 people, per person: i16 id, then per
//!           component per point len(format) f32 (the last one is the confidence). As in the
//!           reference reader, only the first person of each frame is kept; a frame without people
//!           is all zeros with confidence 0.
//! ```
//!
//! The version float is rounded to three decimals before it is matched (0.0, 0.1, 0.2), as both
//! reference readers do. Bytes after the body are ignored (the reference readers ignore them too),
//! and their count is kept in [`PoseFile::trailing_bytes`].
//!
//! Robustness: every read is bounds-checked; no count read from the file is used to allocate memory
//! before it is checked against the bytes that remain (v0.1/v0.2), or against
//! [`MAX_V0_DECODED_VALUES`] for v0.0, whose empty frames expand from 2 bytes to a full frame.

use thiserror::Error;

/// Largest number of values (coordinates + confidences) a v0.0 body may decode to. A v0.0 frame
/// without people costs 2 bytes in the file but decodes to a whole frame of zeros, so its size
/// cannot be bounded by the file length; 16 Mi values (64 MiB of f32) is far above any real clip.
pub const MAX_V0_DECODED_VALUES: usize = 1 << 24;

/// What is wrong with a `.pose` file.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FormatError {
    /// The file ends before a field it must contain.
    #[error("truncated .pose file: {what} needs {needed} bytes at offset {offset}, but only {available} remain")]
    Truncated {
        /// The field being read, e.g. `component 2 point 5 name`.
        what: String,
        /// Byte offset of the field.
        offset: usize,
        /// Bytes the field needs.
        needed: usize,
        /// Bytes left in the file.
        available: usize,
    },
    /// A version this reader (and the reference readers) does not know.
    #[error("unknown .pose version {0} (known: 0.0, 0.1, 0.2)")]
    UnknownVersion(f32),
    /// A string that is not UTF-8.
    #[error("{what} at offset {offset} is not valid UTF-8")]
    BadString { what: String, offset: usize },
    /// A count or size that cannot be right (zero where data is needed, or overflowing sizes).
    #[error("implausible .pose file: {0}")]
    Implausible(String),
}

/// The three dimensions of the header (the video's size in pixels, and a depth range).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Dimensions {
    /// Video width in pixels (the holistic writer multiplies x by it).
    pub width: u16,
    /// Video height in pixels (the holistic writer multiplies y by it).
    pub height: u16,
    /// Depth range; 0 for MediaPipe files.
    pub depth: u16,
}

/// One component of the header: a named group of points (e.g. `POSE_WORLD_LANDMARKS`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Component {
    /// Component name, e.g. `LEFT_HAND_LANDMARKS`.
    pub name: String,
    /// Point format: one letter per stored value, the confidence `C` last, e.g. `XYZC`.
    pub format: String,
    /// Names of the points, in storage order.
    pub points: Vec<String>,
    /// Limbs as pairs of point indices (for drawing; not validated, as in the reference readers).
    pub limbs: Vec<(u16, u16)>,
    /// RGB colours of the limbs.
    pub colors: Vec<[u16; 3]>,
}

impl Component {
    /// Index of a coordinate letter (`X`, `Y`, `Z`, ...) among this component's stored dimensions.
    pub fn dim_index(&self, letter: char) -> Option<usize> {
        self.format
            .chars()
            .filter(|&c| c != 'C')
            .position(|c| c == letter)
    }

    /// Index of a point by name.
    pub fn point_index(&self, name: &str) -> Option<usize> {
        self.points.iter().position(|p| p == name)
    }
}

/// The file's header.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Header {
    /// Format version as stored (0.1 and 0.2 are not exact in f32).
    pub version: f32,
    /// Video dimensions.
    pub dimensions: Dimensions,
    /// The point groups, in storage order.
    pub components: Vec<Component>,
}

impl Header {
    /// Total number of points over all components (the body's point axis).
    pub fn total_points(&self) -> usize {
        self.components.iter().map(|c| c.points.len()).sum()
    }

    /// Number of stored coordinates per point: the longest format minus its confidence letter.
    pub fn dims(&self) -> usize {
        self.components
            .iter()
            .map(|c| c.format.chars().count())
            .max()
            .unwrap_or(0)
            .saturating_sub(1)
    }

    /// A component by name, with the index of its first point on the body's point axis.
    pub fn component(&self, name: &str) -> Option<(usize, &Component)> {
        let mut offset = 0;
        for c in &self.components {
            if c.name == name {
                return Some((offset, c));
            }
            offset += c.points.len();
        }
        None
    }
}

/// The file's body: coordinates and confidences of every point in every frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Body {
    /// Frames per second (stored as u16 before v0.2).
    pub fps: f32,
    /// Number of frames.
    pub frames: usize,
    /// Number of people per frame.
    pub people: usize,
    /// Points per person (all components).
    pub points: usize,
    /// Coordinates per point.
    pub dims: usize,
    /// `data[((frame * people + person) * points + point) * dims + dim]`.
    pub data: Vec<f32>,
    /// `confidence[(frame * people + person) * points + point]`; 0 = not estimated.
    pub confidence: Vec<f32>,
}

impl Body {
    /// Coordinates of one point (a `dims`-long slice).
    pub fn point(&self, frame: usize, person: usize, point: usize) -> &[f32] {
        let i = (frame * self.people + person) * self.points + point;
        &self.data[i * self.dims..(i + 1) * self.dims]
    }

    /// Confidence of one point.
    pub fn confidence(&self, frame: usize, person: usize, point: usize) -> f32 {
        self.confidence[(frame * self.people + person) * self.points + point]
    }
}

/// A parsed `.pose` file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PoseFile {
    pub header: Header,
    pub body: Body,
    /// Bytes after the body, ignored (as the reference readers ignore them).
    pub trailing_bytes: usize,
}

/// The body layouts, by header version.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Version {
    V0_0,
    V0_1,
    V0_2,
}

impl Version {
    /// Match a stored version float the way the reference readers do (rounded to 3 decimals).
    pub fn from_f32(v: f32) -> Result<Version, FormatError> {
        if !v.is_finite() {
            return Err(FormatError::UnknownVersion(v));
        }
        match (f64::from(v) * 1000.0).round() as i64 {
            0 => Ok(Version::V0_0),
            100 => Ok(Version::V0_1),
            200 => Ok(Version::V0_2),
            _ => Err(FormatError::UnknownVersion(v)),
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Version::V0_0 => "0.0",
            Version::V0_1 => "0.1",
            Version::V0_2 => "0.2",
        }
    }
}

/// A bounds-checked little-endian cursor.
struct Cursor<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Cursor<'a> {
    fn remaining(&self) -> usize {
        self.bytes.len() - self.pos
    }

    fn take(&mut self, n: usize, what: &dyn Fn() -> String) -> Result<&'a [u8], FormatError> {
        if n > self.remaining() {
            return Err(FormatError::Truncated {
                what: what(),
                offset: self.pos,
                needed: n,
                available: self.remaining(),
            });
        }
        let s = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    fn u16(&mut self, what: &dyn Fn() -> String) -> Result<u16, FormatError> {
        let b = self.take(2, what)?;
        Ok(u16::from_le_bytes([b[0], b[1]]))
    }

    fn u32(&mut self, what: &dyn Fn() -> String) -> Result<u32, FormatError> {
        let b = self.take(4, what)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    fn f32(&mut self, what: &dyn Fn() -> String) -> Result<f32, FormatError> {
        let b = self.take(4, what)?;
        Ok(f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    fn string(&mut self, what: &dyn Fn() -> String) -> Result<String, FormatError> {
        let len = self.u16(&|| format!("{} (length)", what()))? as usize;
        let offset = self.pos;
        let b = self.take(len, what)?;
        String::from_utf8(b.to_vec()).map_err(|_| FormatError::BadString {
            what: what(),
            offset,
        })
    }

    /// `n` f32 values, checked against the remaining bytes before allocating.
    fn f32_array(&mut self, n: usize, what: &dyn Fn() -> String) -> Result<Vec<f32>, FormatError> {
        let bytes = n.checked_mul(4).ok_or_else(|| {
            FormatError::Implausible(format!("{} has {n} values: too many", what()))
        })?;
        let b = self.take(bytes, what)?;
        Ok(b.chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect())
    }
}

/// Parse a whole `.pose` file.
pub fn read_pose(bytes: &[u8]) -> Result<PoseFile, FormatError> {
    let mut cur = Cursor { bytes, pos: 0 };
    let header = read_header(&mut cur)?;
    let version = Version::from_f32(header.version)?;
    let body = match version {
        Version::V0_0 => read_body_v0_0(&mut cur, &header)?,
        Version::V0_1 | Version::V0_2 => read_body_v0_1_2(&mut cur, &header, version)?,
    };
    Ok(PoseFile {
        header,
        body,
        trailing_bytes: cur.remaining(),
    })
}

/// Parse only the header (cheap: the body is not decoded).
pub fn read_header_only(bytes: &[u8]) -> Result<Header, FormatError> {
    let mut cur = Cursor { bytes, pos: 0 };
    let header = read_header(&mut cur)?;
    Version::from_f32(header.version)?;
    Ok(header)
}

fn read_header(cur: &mut Cursor) -> Result<Header, FormatError> {
    let version = cur.f32(&|| "header version".into())?;
    // Reject unknown versions before reading further: their layout is unknown.
    Version::from_f32(version)?;
    let width = cur.u16(&|| "header width".into())?;
    let height = cur.u16(&|| "header height".into())?;
    let depth = cur.u16(&|| "header depth".into())?;
    let n_components = cur.u16(&|| "header component count".into())? as usize;
    // Each component needs at least 10 bytes (two string lengths and three counts).
    let mut components = Vec::with_capacity(n_components.min(cur.remaining() / 10));
    for ci in 0..n_components {
        let name = cur.string(&|| format!("component {ci} name"))?;
        let format = cur.string(&|| format!("component {ci} ({name}) format"))?;
        let n_points = cur.u16(&|| format!("component {ci} ({name}) point count"))? as usize;
        let n_limbs = cur.u16(&|| format!("component {ci} ({name}) limb count"))? as usize;
        let n_colors = cur.u16(&|| format!("component {ci} ({name}) colour count"))? as usize;
        // A point name needs at least its 2-byte length.
        let mut points = Vec::with_capacity(n_points.min(cur.remaining() / 2));
        for pi in 0..n_points {
            points.push(cur.string(&|| format!("component {ci} ({name}) point {pi} name"))?);
        }
        let limb_bytes = cur.take(n_limbs * 4, &|| {
            format!("component {ci} ({name}) limbs ({n_limbs})")
        })?;
        let limbs = limb_bytes
            .chunks_exact(4)
            .map(|c| {
                (
                    u16::from_le_bytes([c[0], c[1]]),
                    u16::from_le_bytes([c[2], c[3]]),
                )
            })
            .collect();
        let color_bytes = cur.take(n_colors * 6, &|| {
            format!("component {ci} ({name}) colours ({n_colors})")
        })?;
        let colors = color_bytes
            .chunks_exact(6)
            .map(|c| {
                [
                    u16::from_le_bytes([c[0], c[1]]),
                    u16::from_le_bytes([c[2], c[3]]),
                    u16::from_le_bytes([c[4], c[5]]),
                ]
            })
            .collect();
        components.push(Component {
            name,
            format,
            points,
            limbs,
            colors,
        });
    }
    Ok(Header {
        version,
        dimensions: Dimensions {
            width,
            height,
            depth,
        },
        components,
    })
}

/// Check that the header describes any data at all.
fn check_shape(header: &Header) -> Result<(usize, usize), FormatError> {
    if header.components.is_empty() {
        return Err(FormatError::Implausible(
            "the header has no components".into(),
        ));
    }
    let points = header.total_points();
    if points == 0 {
        return Err(FormatError::Implausible(
            "the header's components have no points".into(),
        ));
    }
    if let Some(c) = header.components.iter().find(|c| c.format.is_empty()) {
        return Err(FormatError::Implausible(format!(
            "component {} has an empty point format (it needs at least the confidence letter C)",
            c.name
        )));
    }
    Ok((points, header.dims()))
}

fn read_body_v0_1_2(
    cur: &mut Cursor,
    header: &Header,
    version: Version,
) -> Result<Body, FormatError> {
    let (points, dims) = check_shape(header)?;
    let (fps, stored_frames) = if version == Version::V0_2 {
        let fps = cur.f32(&|| "body fps".into())?;
        (fps, cur.u32(&|| "body frame count".into())? as usize)
    } else {
        let fps = cur.u16(&|| "body fps".into())? as f32;
        (fps, cur.u16(&|| "body frame count".into())? as usize)
    };
    let people = cur.u16(&|| "body people count".into())? as usize;
    let per_frame_bytes = people
        .checked_mul(points)
        .and_then(|n| n.checked_mul(dims + 1))
        .and_then(|n| n.checked_mul(4))
        .ok_or_else(|| {
            FormatError::Implausible(format!("{people} people x {points} points overflow"))
        })?;
    let frames = if version == Version::V0_1 {
        if people == 0 {
            return Err(FormatError::Implausible(
                "v0.1 body with 0 people: the frame count cannot be inferred".into(),
            ));
        }
        let inferred = cur.remaining() / per_frame_bytes;
        if stored_frames != 0 && inferred < stored_frames {
            return Err(FormatError::Truncated {
                what: format!("body of {stored_frames} frames ({per_frame_bytes} bytes each)"),
                offset: cur.pos,
                needed: stored_frames.saturating_mul(per_frame_bytes),
                available: cur.remaining(),
            });
        }
        inferred
    } else {
        stored_frames
    };
    // Check the whole body against the file before allocating any of it.
    let total = frames.checked_mul(per_frame_bytes).ok_or_else(|| {
        FormatError::Implausible(format!(
            "{frames} frames of {per_frame_bytes} bytes overflow"
        ))
    })?;
    if total > cur.remaining() {
        return Err(FormatError::Truncated {
            what: format!(
                "body of {frames} frames x {people} people x {points} points x {dims}+1 values"
            ),
            offset: cur.pos,
            needed: total,
            available: cur.remaining(),
        });
    }
    let data = cur.f32_array(frames * people * points * dims, &|| {
        "body coordinates".into()
    })?;
    let confidence = cur.f32_array(frames * people * points, &|| "body confidences".into())?;
    Ok(Body {
        fps,
        frames,
        people,
        points,
        dims,
        data,
        confidence,
    })
}

fn read_body_v0_0(cur: &mut Cursor, header: &Header) -> Result<Body, FormatError> {
    let (points, dims) = check_shape(header)?;
    let fps = cur.u16(&|| "body fps".into())? as f32;
    let frames = cur.u16(&|| "body frame count".into())? as usize;
    let decoded = frames.saturating_mul(points).saturating_mul(dims + 1);
    if decoded > MAX_V0_DECODED_VALUES {
        return Err(FormatError::Implausible(format!(
            "v0.0 body of {frames} frames x {points} points x {dims}+1 values decodes to {decoded} values \
             (limit {MAX_V0_DECODED_VALUES})"
        )));
    }
    // Each frame needs at least its 2-byte people count.
    if frames * 2 > cur.remaining() {
        return Err(FormatError::Truncated {
            what: format!("body of {frames} frames"),
            offset: cur.pos,
            needed: frames * 2,
            available: cur.remaining(),
        });
    }
    let mut data = vec![0f32; frames * points * dims];
    let mut confidence = vec![0f32; frames * points];
    for f in 0..frames {
        let people = cur.u16(&|| format!("frame {f} people count"))? as usize;
        for p in 0..people {
            cur.take(2, &|| format!("frame {f} person {p} id"))?;
            let mut k = 0;
            for c in &header.components {
                let width = c.format.chars().count();
                let values = cur.f32_array(c.points.len() * width, &|| {
                    format!("frame {f} person {p} component {}", c.name)
                })?;
                if p == 0 {
                    for (i, v) in values.chunks_exact(width).enumerate() {
                        let at = f * points + k + i;
                        data[at * dims..at * dims + width - 1].copy_from_slice(&v[..width - 1]);
                        confidence[at] = v[width - 1];
                    }
                }
                k += c.points.len();
            }
        }
    }
    Ok(Body {
        fps,
        frames,
        people: 1,
        points,
        dims,
        data,
        confidence,
    })
}

impl PoseFile {
    /// Serialise as a v0.2 file (the current layout). Used to build test files; counts that do not
    /// fit the format's fields are an error.
    pub fn to_v0_2_bytes(&self) -> Result<Vec<u8>, FormatError> {
        fn u16_of(n: usize, what: &str) -> Result<u16, FormatError> {
            u16::try_from(n)
                .map_err(|_| FormatError::Implausible(format!("{what} = {n} does not fit in u16")))
        }
        fn put_str(out: &mut Vec<u8>, s: &str) -> Result<(), FormatError> {
            out.extend_from_slice(&u16_of(s.len(), "string length")?.to_le_bytes());
            out.extend_from_slice(s.as_bytes());
            Ok(())
        }
        let h = &self.header;
        let b = &self.body;
        if b.points != h.total_points() || b.dims != h.dims() {
            return Err(FormatError::Implausible(
                "body shape does not match the header".into(),
            ));
        }
        let mut out = Vec::new();
        out.extend_from_slice(&0.2f32.to_le_bytes());
        for d in [h.dimensions.width, h.dimensions.height, h.dimensions.depth] {
            out.extend_from_slice(&d.to_le_bytes());
        }
        out.extend_from_slice(&u16_of(h.components.len(), "components")?.to_le_bytes());
        for c in &h.components {
            put_str(&mut out, &c.name)?;
            put_str(&mut out, &c.format)?;
            for n in [c.points.len(), c.limbs.len(), c.colors.len()] {
                out.extend_from_slice(&u16_of(n, "count")?.to_le_bytes());
            }
            for p in &c.points {
                put_str(&mut out, p)?;
            }
            for (a, z) in &c.limbs {
                out.extend_from_slice(&a.to_le_bytes());
                out.extend_from_slice(&z.to_le_bytes());
            }
            for rgb in &c.colors {
                for v in rgb {
                    out.extend_from_slice(&v.to_le_bytes());
                }
            }
        }
        out.extend_from_slice(&b.fps.to_le_bytes());
        let frames = u32::try_from(b.frames)
            .map_err(|_| FormatError::Implausible("too many frames".into()))?;
        out.extend_from_slice(&frames.to_le_bytes());
        out.extend_from_slice(&u16_of(b.people, "people")?.to_le_bytes());
        for v in b.data.iter().chain(&b.confidence) {
            out.extend_from_slice(&v.to_le_bytes());
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tiny() -> PoseFile {
        let header = Header {
            version: 0.2,
            dimensions: Dimensions {
                width: 10,
                height: 20,
                depth: 0,
            },
            components: vec![Component {
                name: "A".into(),
                format: "XYZC".into(),
                points: vec!["P0".into(), "P1".into()],
                limbs: vec![(0, 1)],
                colors: vec![[255, 0, 0]],
            }],
        };
        let body = Body {
            fps: 25.0,
            frames: 2,
            people: 1,
            points: 2,
            dims: 3,
            data: (0..12).map(|i| i as f32).collect(),
            confidence: vec![1.0, 0.5, 0.0, 1.0],
        };
        PoseFile {
            header,
            body,
            trailing_bytes: 0,
        }
    }

    #[test]
    fn v0_2_round_trip() {
        let f = tiny();
        let bytes = f.to_v0_2_bytes().unwrap();
        let back = read_pose(&bytes).unwrap();
        assert_eq!(back, f);
        assert_eq!(back.body.point(1, 0, 1), &[9.0, 10.0, 11.0]);
        assert_eq!(back.body.confidence(1, 0, 0), 0.0);
    }

    #[test]
    fn v0_1_infers_frames_from_length_like_the_python_reader() {
        let f = tiny();
        let v2 = f.to_v0_2_bytes().unwrap();
        // Rewrite as v0.1: version 0.1, body header u16 fps, u16 frames (0 = "too many"), u16 people.
        let header_len = v2.len() - 4 - 4 - 2 - 4 * 16;
        let mut v1 = Vec::new();
        v1.extend_from_slice(&0.1f32.to_le_bytes());
        v1.extend_from_slice(&v2[4..header_len]);
        v1.extend_from_slice(&25u16.to_le_bytes());
        v1.extend_from_slice(&0u16.to_le_bytes());
        v1.extend_from_slice(&1u16.to_le_bytes());
        v1.extend_from_slice(&v2[header_len + 10..]);
        let back = read_pose(&v1).unwrap();
        assert_eq!(back.body.frames, 2);
        assert_eq!(back.body.data, f.body.data);
        assert_eq!(back.body.confidence, f.body.confidence);
        assert_eq!(back.body.fps, 25.0);
    }

    #[test]
    fn v0_0_keeps_the_first_person_and_zero_fills_empty_frames() {
        let f = tiny();
        let v2 = f.to_v0_2_bytes().unwrap();
        let header_len = v2.len() - 4 - 4 - 2 - 4 * 16;
        let mut v0 = Vec::new();
        v0.extend_from_slice(&0.0f32.to_le_bytes());
        v0.extend_from_slice(&v2[4..header_len]);
        v0.extend_from_slice(&30u16.to_le_bytes());
        v0.extend_from_slice(&2u16.to_le_bytes());
        // Frame 0: two people; frame 1: none.
        v0.extend_from_slice(&2u16.to_le_bytes());
        for person in 0..2 {
            v0.extend_from_slice(&(person as i16).to_le_bytes());
            for pt in 0..2 {
                for v in [pt as f32, 1.0 + person as f32, 2.0, 0.75] {
                    v0.extend_from_slice(&v.to_le_bytes());
                }
            }
        }
        v0.extend_from_slice(&0u16.to_le_bytes());
        let back = read_pose(&v0).unwrap();
        assert_eq!(back.body.frames, 2);
        assert_eq!(back.body.people, 1);
        assert_eq!(back.body.point(0, 0, 1), &[1.0, 1.0, 2.0]);
        assert_eq!(back.body.confidence(0, 0, 1), 0.75);
        assert_eq!(back.body.point(1, 0, 0), &[0.0, 0.0, 0.0]);
        assert_eq!(back.body.confidence(1, 0, 0), 0.0);
    }

    #[test]
    fn unknown_version_is_an_error() {
        let mut bytes = tiny().to_v0_2_bytes().unwrap();
        bytes[..4].copy_from_slice(&0.3f32.to_le_bytes());
        assert!(matches!(
            read_pose(&bytes),
            Err(FormatError::UnknownVersion(_))
        ));
        bytes[..4].copy_from_slice(&f32::NAN.to_le_bytes());
        assert!(matches!(
            read_pose(&bytes),
            Err(FormatError::UnknownVersion(_))
        ));
    }

    #[test]
    fn huge_frame_count_is_rejected_before_allocating() {
        let f = tiny();
        let mut bytes = f.to_v0_2_bytes().unwrap();
        let at = bytes.len() - 4 * 16 - 2 - 4;
        bytes[at..at + 4].copy_from_slice(&u32::MAX.to_le_bytes());
        match read_pose(&bytes) {
            Err(FormatError::Truncated { needed, .. }) => assert!(needed > bytes.len()),
            other => panic!("expected Truncated, got {other:?}"),
        }
    }
}
