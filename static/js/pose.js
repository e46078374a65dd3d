// A small, bounds-checked reader of the pose-format project's `.pose` files (body versions 0.1 and
// 0.2), for drawing the video-frame landmarks next to the imported demonstration. The service imports
// the file on its own (crates/core/src/pose); this reader only draws, so a file it cannot read still
// imports on the server, and the page then says why the landmarks are not shown.
//
// Layout (the same as crates/core/src/pose/format.rs's header comment; all little-endian; a *string*
// is a u16 byte length then that many UTF-8 bytes):
//
//   header  f32 version
//           u16 width, u16 height, u16 depth
//           u16 number of components, then per component:
//               string name, string point format (e.g. "XYZC": the dimensions, then C = confidence)
//               u16 points, u16 limbs, u16 colours
//               points x string point name
//               limbs  x (u16 from, u16 to)
//               colours x (u16 r, u16 g, u16 b)
//   body v0.2 f32 fps, u32 frames, u16 people
//             f32 data[frames][people][points][dims]     (dims = longest format - 1, all points)
//             f32 confidence[frames][people][points]
//   body v0.1 u16 fps, u16 frames, u16 people, then the same two arrays; the frame count is inferred
//             from the bytes left (the u16 field overflows; 0 is stored for clips of 65535+ frames)
//   body v0.0 (per-frame people lists): not read here; reported as unsupported.
//
// The version float is rounded to three decimals before it is matched, as the reference readers do.
// Every read is checked against the bytes that remain, and the whole body against the file's length
// before anything is allocated.

/** What is wrong with a `.pose` file: `what` field, at byte `offset`, needing `needed` bytes. */
export class PoseFormatError extends Error {
  constructor(message, { what = null, offset = null, needed = null, available = null } = {}) {
    super(message);
    this.name = 'PoseFormatError';
    /** The field being read when it went wrong (e.g. `component 2 point 5 name`). */
    this.what = what;
    /** Byte offset of that field. */
    this.offset = offset;
    /** Bytes the field needs (truncation only). */
    this.needed = needed;
    /** Bytes left in the file at that offset (truncation only). */
    this.available = available;
  }
}

const UTF8 = new TextDecoder('utf-8', { fatal: true });

/** A bounds-checked little-endian cursor over an ArrayBuffer. */
class Cursor {
  constructor(buffer) {
    this.view = new DataView(buffer);
    this.bytes = new Uint8Array(buffer);
    this.pos = 0;
  }

  remaining() {
    return this.view.byteLength - this.pos;
  }

  /** Checks that `n` bytes remain for `what`, and returns the offset where they start. */
  take(n, what) {
    if (!(n <= this.remaining())) {
      throw new PoseFormatError(
        `truncated .pose file: ${what} needs ${n} bytes at offset ${this.pos}, but only ${this.remaining()} remain`,
        { what, offset: this.pos, needed: n, available: this.remaining() },
      );
    }
    const at = this.pos;
    this.pos += n;
    return at;
  }

  u16(what) {
    return this.view.getUint16(this.take(2, what), true);
  }

  u32(what) {
    return this.view.getUint32(this.take(4, what), true);
  }

  f32(what) {
    return this.view.getFloat32(this.take(4, what), true);
  }

  string(what) {
    const len = this.u16(`${what} (length)`);
    const at = this.take(len, what);
    try {
      return UTF8.decode(this.bytes.subarray(at, at + len));
    } catch (_) {
      throw new PoseFormatError(`${what} at offset ${at} is not valid UTF-8`, { what, offset: at });
    }
  }

  /** `n` f32 values into a new Float32Array (checked before allocating). */
  f32Array(n, what) {
    const at = this.take(n * 4, what);
    const out = new Float32Array(n);
    for (let i = 0; i < n; i++) out[i] = this.view.getFloat32(at + 4 * i, true);
    return out;
  }
}

/** The body layout of a stored version float ('0.0', '0.1', '0.2'), or null when unknown. */
export function versionOf(v) {
  if (!Number.isFinite(v)) return null;
  return { 0: '0.0', 100: '0.1', 200: '0.2' }[Math.round(v * 1000)] ?? null;
}

function readHeader(cur) {
  const version = cur.f32('header version');
  const label = versionOf(version);
  if (label === null) {
    throw new PoseFormatError(`unknown .pose version ${version} (known: 0.0, 0.1, 0.2)`, { what: 'header version', offset: 0 });
  }
  const width = cur.u16('header width');
  const height = cur.u16('header height');
  const depth = cur.u16('header depth');
  const nComponents = cur.u16('header component count');
  const components = [];
  let first = 0;
  for (let ci = 0; ci < nComponents; ci++) {
    const name = cur.string(`component ${ci} name`);
    const format = cur.string(`component ${ci} (${name}) format`);
    const nPoints = cur.u16(`component ${ci} (${name}) point count`);
    const nLimbs = cur.u16(`component ${ci} (${name}) limb count`);
    const nColours = cur.u16(`component ${ci} (${name}) colour count`);
    const points = [];
    for (let pi = 0; pi < nPoints; pi++) points.push(cur.string(`component ${ci} (${name}) point ${pi} name`));
    const limbsAt = cur.take(nLimbs * 4, `component ${ci} (${name}) limbs (${nLimbs})`);
    const limbs = [];
    for (let l = 0; l < nLimbs; l++) limbs.push([cur.view.getUint16(limbsAt + 4 * l, true), cur.view.getUint16(limbsAt + 4 * l + 2, true)]);
    cur.take(nColours * 6, `component ${ci} (${name}) colours (${nColours})`);
    components.push({ name, format, points, limbs, first });
    first += nPoints;
  }
  return { version, versionLabel: label, width, height, depth, components };
}

/**
 * Parses a whole `.pose` file (v0.1 or v0.2 body). Returns
 * `{version, versionLabel, width, height, depth, components: [{name, format, points, limbs, first}],
 *   fps, frames, people, points, dims, data, confidence, trailingBytes}`
 * with `data[((frame * people + person) * points + point) * dims + dim]` and
 * `confidence[(frame * people + person) * points + point]` (Float32Array; 0 = not estimated), and
 * `first` = the component's first index on the body's point axis. Throws PoseFormatError.
 */
export function readPose(buffer) {
  if (!(buffer instanceof ArrayBuffer)) throw new PoseFormatError('a .pose file must be given as an ArrayBuffer');
  const cur = new Cursor(buffer);
  const header = readHeader(cur);
  if (header.versionLabel === '0.0') {
    throw new PoseFormatError('.pose version 0.0 (per-frame people lists) is not read by the page; the service imports it', {
      what: 'header version',
      offset: 0,
    });
  }
  if (!header.components.length) throw new PoseFormatError('implausible .pose file: the header has no components');
  const points = header.components.reduce((n, c) => n + c.points.length, 0);
  if (points === 0) throw new PoseFormatError("implausible .pose file: the header's components have no points");
  const empty = header.components.find((c) => c.format.length === 0);
  if (empty) {
    throw new PoseFormatError(
      `implausible .pose file: component ${empty.name} has an empty point format (it needs at least the confidence letter C)`,
    );
  }
  const dims = header.components.reduce((m, c) => Math.max(m, [...c.format].length), 0) - 1;
  let fps;
  let storedFrames;
  if (header.versionLabel === '0.2') {
    fps = cur.f32('body fps');
    storedFrames = cur.u32('body frame count');
  } else {
    fps = cur.u16('body fps');
    storedFrames = cur.u16('body frame count');
  }
  const people = cur.u16('body people count');
  const perFrameBytes = people * points * (dims + 1) * 4;
  let frames = storedFrames;
  if (header.versionLabel === '0.1') {
    if (people === 0) throw new PoseFormatError('implausible .pose file: v0.1 body with 0 people: the frame count cannot be inferred');
    const inferred = Math.floor(cur.remaining() / perFrameBytes);
    if (storedFrames !== 0 && inferred < storedFrames) {
      const what = `body of ${storedFrames} frames (${perFrameBytes} bytes each)`;
      throw new PoseFormatError(
        `truncated .pose file: ${what} needs ${storedFrames * perFrameBytes} bytes at offset ${cur.pos}, but only ${cur.remaining()} remain`,
        { what, offset: cur.pos, needed: storedFrames * perFrameBytes, available: cur.remaining() },
      );
    }
    frames = inferred;
  }
  // The whole body against the file before allocating any of it.
  const what = `body of ${frames} frames x ${people} people x ${points} points x ${dims}+1 values`;
  const total = frames * perFrameBytes;
  if (total > cur.remaining()) {
    throw new PoseFormatError(`truncated .pose file: ${what} needs ${total} bytes at offset ${cur.pos}, but only ${cur.remaining()} remain`, {
      what,
      offset: cur.pos,
      needed: total,
      available: cur.remaining(),
    });
  }
  const data = cur.f32Array(frames * people * points * dims, 'body coordinates');
  const confidence = cur.f32Array(frames * people * points, 'body confidences');
  return { ...header, fps, frames, people, points, dims, data, confidence, trailingBytes: cur.remaining() };
}

/** A component by name, or null. */
export function component(pose, name) {
  return pose.components.find((c) => c.name === name) || null;
}

/** Index of a coordinate letter ('X', 'Y', ...) among a component's stored dimensions, or -1. */
export function dimIndex(comp, letter) {
  return [...comp.format].filter((c) => c !== 'C').indexOf(letter);
}

/** `[x, y]` image coordinates and confidence of a component's point `k` in one frame and person. */
export function pointXY(pose, comp, k, frame, person = 0) {
  const i = (frame * pose.people + person) * pose.points + comp.first + k;
  const ix = dimIndex(comp, 'X');
  const iy = dimIndex(comp, 'Y');
  return {
    x: ix < 0 ? NaN : pose.data[i * pose.dims + ix],
    y: iy < 0 ? NaN : pose.data[i * pose.dims + iy],
    c: pose.confidence[i],
  };
}
