// Unit tests of the page's `.pose` reader (static/js/pose.js) and of what the landmarks panel draws
// (static/js/landmarks.js), in node: no browser needed. Small files are built here by a writer of the
// layout written out below, independently of the reader.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { PoseFormatError, readPose, versionOf } from '../../static/js/pose.js';
import { BODY_POINTS, clipFrameAt, landmarkFigure, viewBox } from '../../static/js/landmarks.js';

const HERE = path.dirname(fileURLToPath(import.meta.url));
const ROOT = path.resolve(HERE, '..', '..');
const SHARED = process.env.SIGNMOTION_SHARED || path.resolve(ROOT, '..', 'shared');
const CLIP = path.join(SHARED, 'data', 'pose', 'sign_example_97f.pose');

/**
 * Writes a v0.1 or v0.2 file: `components` [{name, format, points: [names], limbs: [[a, b]]}],
 * `frames` x `people` x all points of `[x, y, z]` and confidences from `value(f, p, k)`.
 */
function writePose({ version = 0.2, width = 320, height = 240, components, fps = 25, frames, people = 1, storedFrames = frames, value }) {
  const bytes = [];
  const u16 = (v) => bytes.push(v & 0xff, (v >> 8) & 0xff);
  const u32 = (v) => bytes.push(v & 0xff, (v >> 8) & 0xff, (v >> 16) & 0xff, (v >>> 24) & 0xff);
  const f32 = (v) => {
    const b = new Uint8Array(new Float32Array([v]).buffer);
    bytes.push(...b); // the test machine is little-endian like every browser
  };
  const str = (s) => {
    const b = Buffer.from(s, 'utf8');
    u16(b.length);
    bytes.push(...b);
  };
  f32(version);
  u16(width);
  u16(height);
  u16(0);
  u16(components.length);
  for (const c of components) {
    str(c.name);
    str(c.format);
    u16(c.points.length);
    u16(c.limbs.length);
    u16(1);
    for (const p of c.points) str(p);
    for (const [a, b] of c.limbs) u16(a), u16(b);
    u16(255), u16(0), u16(0);
  }
  if (version === 0.2) f32(fps), u32(storedFrames), u16(people);
  else u16(fps), u16(storedFrames), u16(people);
  const total = components.reduce((n, c) => n + c.points.length, 0);
  for (let f = 0; f < frames; f++) for (let p = 0; p < people; p++) for (let k = 0; k < total; k++) for (const v of value(f, p, k).xyz) f32(v);
  for (let f = 0; f < frames; f++) for (let p = 0; p < people; p++) for (let k = 0; k < total; k++) f32(value(f, p, k).c);
  return new Uint8Array(bytes).buffer;
}

const HAND_POINTS = ['WRIST', 'THUMB_TIP', 'INDEX_FINGER_TIP'];
const COMPONENTS = [
  { name: 'POSE_LANDMARKS', format: 'XYZC', points: ['NOSE', 'LEFT_SHOULDER', 'RIGHT_SHOULDER', 'LEFT_KNEE'], limbs: [[1, 2], [0, 1], [1, 3]] },
  { name: 'LEFT_HAND_LANDMARKS', format: 'XYZC', points: HAND_POINTS, limbs: [[0, 1], [0, 2]] },
  { name: 'RIGHT_HAND_LANDMARKS', format: 'XYZC', points: HAND_POINTS, limbs: [[0, 1], [0, 2]] },
];
/** Point k of frame f at (10 f + k, 100 + k); the nose is never seen, the right hand only from frame 1. */
const VALUE = (f, p, k) => ({ xyz: [10 * f + k, 100 + k, -0.5], c: k === 0 || (k >= 7 && f === 0) ? 0 : 0.9 });
const small = (opts = {}) => writePose({ components: COMPONENTS, frames: 3, value: VALUE, ...opts });

test('the reader decodes a v0.2 file: header, sizes, coordinates and confidences', () => {
  const pose = readPose(small());
  assert.equal(pose.versionLabel, '0.2');
  assert.deepEqual([pose.width, pose.height, pose.fps, pose.frames, pose.people, pose.points, pose.dims], [320, 240, 25, 3, 1, 10, 3]);
  assert.deepEqual(pose.components.map((c) => [c.name, c.first, c.points.length]), [
    ['POSE_LANDMARKS', 0, 4],
    ['LEFT_HAND_LANDMARKS', 4, 3],
    ['RIGHT_HAND_LANDMARKS', 7, 3],
  ]);
  assert.deepEqual(pose.components[0].limbs, [[1, 2], [0, 1], [1, 3]]);
  // frame 2, point 5: (25, 105, -0.5), confidence 0.9
  const i = 2 * 10 + 5;
  assert.deepEqual([...pose.data.slice(i * 3, i * 3 + 3)], [25, 105, -0.5]);
  assert.ok(Math.abs(pose.confidence[i] - 0.9) < 1e-6);
  assert.equal(pose.confidence[0], 0);
  assert.equal(pose.trailingBytes, 0);
});

test('a v0.1 file: u16 fps and frame count, the frame count inferred from the bytes left', () => {
  const pose = readPose(small({ version: 0.1, storedFrames: 0 }));
  assert.equal(pose.versionLabel, '0.1');
  assert.equal(pose.frames, 3, 'stored 0 (as for long clips): inferred from the body size');
  assert.equal(pose.fps, 25);
  assert.throws(() => readPose(small({ version: 0.1, storedFrames: 7 })), (e) => e instanceof PoseFormatError && /truncated .*7 frames/.test(e.message));
});

test('a truncated buffer gives a clear truncation error at every length, never another exception', () => {
  const full = new Uint8Array(small());
  for (let n = 0; n < full.length; n++) {
    const cut = full.slice(0, n).buffer;
    assert.throws(
      () => readPose(cut),
      (e) => {
        assert.ok(e instanceof PoseFormatError, `length ${n}: ${e}`);
        assert.match(e.message, /^truncated \.pose file: .+ needs \d+ bytes at offset \d+, but only \d+ remain$/, `length ${n}`);
        assert.ok(e.offset <= n && e.available === n - e.offset && e.needed > e.available, `length ${n}: ${JSON.stringify(e)}`);
        return true;
      },
    );
  }
  // Where it stops is named: a cut inside the first point name, and one inside the body.
  assert.throws(() => readPose(full.slice(0, 40).buffer), /component 0 \(POSE_LANDMARKS\) point \d name/);
  assert.throws(() => readPose(full.slice(0, full.length - 4).buffer), /body of 3 frames x 1 people x 10 points x 3\+1 values needs 480 bytes at offset 283, but only 476 remain/);
});

test('unknown versions, v0.0, empty formats and broken strings are refused with what is wrong', () => {
  const bytes = new Uint8Array(small());
  const withVersion = (v) => {
    const b = bytes.slice();
    new DataView(b.buffer).setFloat32(0, v, true);
    return b.buffer;
  };
  assert.throws(() => readPose(withVersion(0.3)), /unknown \.pose version 0\.3/);
  assert.throws(() => readPose(withVersion(NaN)), /unknown \.pose version NaN/);
  assert.throws(() => readPose(withVersion(0)), /version 0\.0 .* not read by the page/);
  assert.equal(versionOf(Math.fround(0.1)), '0.1');
  assert.throws(() => readPose(writePose({ components: [{ ...COMPONENTS[0], format: '' }], frames: 1, value: VALUE })), /empty point format/);
  assert.throws(() => readPose(writePose({ components: [], frames: 1, value: VALUE })), /no components/);
  // The first component name's first byte made invalid UTF-8 (offset 14: after 12 header bytes and its length).
  const bad = bytes.slice();
  bad[14] = 0xff;
  assert.throws(() => readPose(bad.buffer), /component 0 name at offset 14 is not valid UTF-8/);
  assert.throws(() => readPose('not a buffer'), PoseFormatError);
});

test('a header claiming a huge body is refused before anything is allocated', () => {
  const b = new Uint8Array(small());
  // The u32 frame count sits 6 bytes before the coordinates (f32 fps, u32 frames, u16 people).
  const bodyAt = b.length - 3 * 10 * 16 - 6;
  new DataView(b.buffer).setUint32(bodyAt, 0xffffffff, true);
  assert.throws(() => readPose(b.buffer), /truncated \.pose file: body of 4294967295 frames .* needs 687194767200 bytes/);
});

test('the landmarks drawn leave out points of confidence 0 and limbs with an unseen end', () => {
  const pose = readPose(small());
  const f0 = landmarkFigure(pose, 0);
  // Body: the nose unseen, LEFT_KNEE not among the drawn body points; left hand seen; right hand unseen in frame 0.
  assert.deepEqual(f0.parts, { body: { seen: 2, of: 3 }, 'left hand': { seen: 3, of: 3 }, 'right hand': { seen: 0, of: 3 } });
  assert.equal(f0.dots.length, 5);
  assert.deepEqual(
    f0.segments.map((s) => s.side),
    ['centre', 'left', 'left'],
    'shoulder line (centre) and two left-hand limbs; nose-shoulder and shoulder-knee are not drawn',
  );
  assert.deepEqual(f0.dots.filter((d) => d.part === 'left hand').map((d) => [d.x, d.y]), [[4, 104], [5, 105], [6, 106]]);
  const f2 = landmarkFigure(pose, 2);
  assert.equal(f2.dots.length, 8, 'the right hand is seen in frame 2');
  assert.equal(f2.dots.filter((d) => d.side === 'right').length, 4, 'the right shoulder and the right hand');
  assert.ok(BODY_POINTS.includes('NOSE') && BODY_POINTS.length === 9);
});

test('the drawn region is the video frame widened to out-of-frame landmarks, by at most half a frame', () => {
  // Drawn points reach x = 29 (frame 2, the right hand's last point) and y = 109; unseen ones do not count.
  const inside = viewBox(readPose(small({ width: 320, height: 240 })));
  assert.deepEqual(inside, { x0: -6.4, y0: -6.4, x1: 326.4, y1: 246.4 }, 'all inside: the frame plus a 2% border');
  const wide = viewBox(readPose(small({ width: 20, height: 200 })));
  assert.deepEqual(wide, { x0: -4, y0: -4, x1: 33, y1: 204 }, 'x widened to the point at 29');
  const capped = viewBox(readPose(small({ width: 10, height: 50 })));
  assert.deepEqual(capped, { x0: -1, y0: -1, x1: 16, y1: 76 }, 'widened by half the frame at most: x to 15, y to 75');
});

test('path points map to clip frames by normalised phase (first to first, last to last)', () => {
  assert.equal(clipFrameAt(0, 97), 0);
  assert.equal(clipFrameAt(1, 97), 96);
  assert.equal(clipFrameAt(0.5, 97), 48);
  assert.equal(clipFrameAt(10 / 49, 97), 20, 'path point 10 of 50: phase 10/49, frame 19.59 -> 20');
  assert.equal(clipFrameAt(-0.2, 97), 0);
  assert.equal(clipFrameAt(1.5, 97), 96);
  assert.equal(clipFrameAt(NaN, 97), 0);
  assert.equal(clipFrameAt(0.7, 1), 0);
});

test('the shared clip sign_example_97f.pose reads as its README describes it', (t) => {
  if (!fs.existsSync(CLIP)) {
    t.skip(`skipped: shared data not found at ${CLIP}`);
    return;
  }
  const buf = fs.readFileSync(CLIP);
  const ab = buf.buffer.slice(buf.byteOffset, buf.byteOffset + buf.byteLength);
  const pose = readPose(ab);
  assert.deepEqual([pose.versionLabel, pose.width, pose.height, pose.fps, pose.frames, pose.people], ['0.2', 320, 240, 25, 97, 1]);
  assert.deepEqual(pose.components.map((c) => [c.name, c.points.length]), [
    ['POSE_LANDMARKS', 33],
    ['FACE_LANDMARKS', 468],
    ['LEFT_HAND_LANDMARKS', 21],
    ['RIGHT_HAND_LANDMARKS', 21],
    ['POSE_WORLD_LANDMARKS', 33],
  ]);
  assert.equal(pose.trailingBytes, 0);
  // Truncated copies of the real file: clear errors, in the header and in the body.
  for (const n of [3, 100, 14000, 14810, 500_000, ab.byteLength - 1]) {
    assert.throws(() => readPose(ab.slice(0, n)), (e) => e instanceof PoseFormatError && /^truncated/.test(e.message), `length ${n}`);
  }
});
