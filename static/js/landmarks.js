// The "Video landmarks" panel: the uploaded `.pose` clip's image-space landmarks (MediaPipe Holistic
// POSE_LANDMARKS upper body and both hands' skeletons) for the frame that matches the 3D view's path
// point, drawn on a 2D canvas in the video's pixel coordinates (y down, aspect kept).

import { component, pointXY } from './pose.js';

/** The signer's left and right, as drawn here and named in the legend (the signer's own sides). */
export const SIDE_COLOURS = { left: '#7b3fb5', right: '#0f8a5f', centre: '#5d6875' };

/**
 * The body points drawn, by their POSE_LANDMARKS name (MediaPipe indices 0 nose, 11/12 shoulders,
 * 13/14 elbows, 15/16 wrists, 23/24 hips); the face is the nose only.
 */
export const BODY_POINTS = [
  'NOSE',
  'LEFT_SHOULDER',
  'RIGHT_SHOULDER',
  'LEFT_ELBOW',
  'RIGHT_ELBOW',
  'LEFT_WRIST',
  'RIGHT_WRIST',
  'LEFT_HIP',
  'RIGHT_HIP',
];
/** The hand components and the side they belong to ("LEFT" is the signer's left). */
export const HAND_COMPONENTS = [
  ['LEFT_HAND_LANDMARKS', 'left'],
  ['RIGHT_HAND_LANDMARKS', 'right'],
];

/**
 * The clip frame shown for a path point. The service resamples the demonstration uniformly in time
 * to the result's N path points (crates/core/src/preprocess.rs `resample`: t_k = t0 + (t1 - t0) k/(N-1),
 * t0 and t1 the first and last frame times), and the importer gives clip frame f the time f / fps
 * (crates/core/src/pose/holistic.rs), so t0 = 0 and t1 = (F - 1) / fps. Path point k is therefore at
 * the normalised phase s = k / (N - 1) and at clip frame s (F - 1), shown rounded to the nearest frame.
 * (The result's own `times` are not used: its timing step may stretch segments for velocity limits.)
 */
export function clipFrameAt(phase, frames) {
  if (!(frames > 0)) return 0;
  const s = Number.isFinite(phase) ? Math.min(1, Math.max(0, phase)) : 0;
  return Math.round(s * (frames - 1));
}

const sideOfName = (name) => (name.startsWith('LEFT_') ? 'left' : name.startsWith('RIGHT_') ? 'right' : 'centre');
const visible = (p) => p.c > 0 && Number.isFinite(p.x) && Number.isFinite(p.y);

/**
 * What is drawn for one frame: `{dots: [{x, y, side, part}], segments: [{a, b, side}], parts}` where
 * `parts` counts, per part ('body', 'left hand', 'right hand'), the visible points and all points
 * (null when the file has no such component). Points with confidence 0 are left out, and a limb
 * (from the file's own limb list) only when both its ends are visible.
 */
export function landmarkFigure(pose, frame, person = 0) {
  const dots = [];
  const segments = [];
  const parts = { body: null, 'left hand': null, 'right hand': null };
  const body = component(pose, 'POSE_LANDMARKS');
  if (body) {
    const idx = BODY_POINTS.map((n) => body.points.indexOf(n)).filter((k) => k >= 0);
    const at = new Map(idx.map((k) => [k, pointXY(pose, body, k, frame, person)]));
    for (const [a, b] of body.limbs) {
      const pa = at.get(a);
      const pb = at.get(b);
      if (!pa || !pb || !visible(pa) || !visible(pb)) continue;
      const sa = sideOfName(body.points[a]);
      segments.push({ a: pa, b: pb, side: sa === sideOfName(body.points[b]) ? sa : 'centre' });
    }
    let seen = 0;
    for (const [k, p] of at) {
      if (!visible(p)) continue;
      seen++;
      dots.push({ x: p.x, y: p.y, side: sideOfName(body.points[k]), part: 'body' });
    }
    parts.body = { seen, of: idx.length };
  }
  for (const [name, side] of HAND_COMPONENTS) {
    const hand = component(pose, name);
    if (!hand) continue;
    const pts = hand.points.map((_, k) => pointXY(pose, hand, k, frame, person));
    for (const [a, b] of hand.limbs) {
      if (pts[a] && pts[b] && visible(pts[a]) && visible(pts[b])) segments.push({ a: pts[a], b: pts[b], side });
    }
    let seen = 0;
    for (const p of pts) {
      if (!visible(p)) continue;
      seen++;
      dots.push({ x: p.x, y: p.y, side, part: `${side} hand` });
    }
    parts[`${side} hand`] = { seen, of: pts.length };
  }
  return { dots, segments, parts };
}

/** The body wrists' image paths over the whole clip (visible frames only), for faint trails. */
function wristTrails(pose, person) {
  const body = component(pose, 'POSE_LANDMARKS');
  if (!body) return [];
  return ['left', 'right'].map((side) => {
    const k = body.points.indexOf(`${side.toUpperCase()}_WRIST`);
    const runs = [];
    let run = [];
    for (let f = 0; k >= 0 && f < pose.frames; f++) {
      const p = pointXY(pose, body, k, f, person);
      if (visible(p)) {
        run.push(p);
      } else if (run.length) {
        runs.push(run);
        run = [];
      }
    }
    if (run.length) runs.push(run);
    return { side, runs };
  });
}

/**
 * The image region drawn: the video frame, widened to the landmarks the estimator placed outside it
 * over the whole clip (MediaPipe extrapolates, e.g. hips below the frame), by at most half the
 * frame's size per side, plus a 2% border. `{x0, y0, x1, y1}` in image pixels.
 */
export function viewBox(pose, person = 0) {
  const W = pose.width;
  const H = pose.height;
  let [x0, y0, x1, y1] = [0, 0, W, H];
  for (let f = 0; f < pose.frames; f++) {
    for (const d of landmarkFigure(pose, f, person).dots) {
      x0 = Math.min(x0, d.x);
      x1 = Math.max(x1, d.x);
      y0 = Math.min(y0, d.y);
      y1 = Math.max(y1, d.y);
    }
  }
  const pad = 0.02 * Math.max(W, H);
  return {
    x0: Math.max(x0, -0.5 * W) - pad,
    y0: Math.max(y0, -0.5 * H) - pad,
    x1: Math.min(x1, 1.5 * W) + pad,
    y1: Math.min(y1, 1.5 * H) + pad,
  };
}

const fmtPart = (name, p) => (p === null ? `${name}: not in the file` : p.seen ? `${name} ${p.seen}/${p.of}` : `${name} not seen`);

/** The panel: `root` holds a canvas, a readout, a legend and a note (see static/index.html). */
export class LandmarksPanel {
  constructor(root) {
    this.root = root;
    this.canvas = root.querySelector('canvas');
    this.readout = root.querySelector('.readout');
    this.summary = root.querySelector('.lm-summary');
    this.note = root.querySelector('.lm-note');
    this.pose = null;
    this.name = '';
    this.person = 0;
    this.frame = 0;
    this.phase = 0;
    for (const sw of root.querySelectorAll('.swatch[data-side]')) sw.style.background = SIDE_COLOURS[sw.dataset.side];
  }

  /** Shows `pose` (a readPose result) of the file `name`, or hides the panel when `pose` is null. */
  setPose(pose, name) {
    this.pose = pose;
    this.name = name || '';
    this.phase = 0;
    this.root.dataset.state = pose ? 'drawn' : 'none';
    this.root.hidden = !pose;
    this.root.closest('.viewer-row')?.classList.toggle('with-landmarks', !!pose);
    if (!pose) return;
    this.canvas.hidden = false;
    this.trails = wristTrails(pose, this.person);
    this.box = viewBox(pose, this.person);
    const notes = [`${pose.width}×${pose.height} px video, ${pose.frames} frames at ${Number(pose.fps.toFixed(3))} fps (.pose v${pose.versionLabel}).`];
    if (pose.people > 1) notes.push(`Person 1 of ${pose.people} shown.`);
    if (!component(pose, 'POSE_LANDMARKS')) notes.push('The file has no POSE_LANDMARKS component.');
    notes.push('Light rectangle: the video frame (points the estimator placed outside it are drawn too). Faint lines: the wrists over the whole clip.');
    this.note.textContent = notes.join(' ');
    const { x0, y0, x1, y1 } = this.box;
    this.canvas.style.aspectRatio = `${x1 - x0} / ${y1 - y0}`;
    this.showPhase(this.phase);
  }

  /** Shows that the page could not read the file (the service's import is independent of this). */
  setError(name, err) {
    this.pose = null;
    this.root.hidden = false;
    this.root.dataset.state = 'error';
    this.root.closest('.viewer-row')?.classList.add('with-landmarks');
    this.canvas.hidden = true;
    this.root.dataset.visible = '';
    this.readout.textContent = '';
    this.summary.textContent = '';
    this.note.textContent = `The page could not read the landmarks of ${name}: ${err?.message || err}. (The service imported the file on its own.)`;
  }

  /** Shows the frame at normalised phase `s` of the result's path points (see clipFrameAt). */
  showPhase(s) {
    this.phase = s;
    if (!this.pose) return;
    const pose = this.pose;
    const usable = pose.frames > 0 && pose.people > 0 && pose.width > 0 && pose.height > 0;
    if (!usable) {
      this.canvas.hidden = true;
      this.root.dataset.visible = '0';
      this.readout.textContent = '';
      this.summary.textContent = `Nothing to draw: ${pose.frames} frames, ${pose.people} people, ${pose.width}×${pose.height} px video.`;
      return;
    }
    this.frame = clipFrameAt(s, pose.frames);
    const fig = landmarkFigure(pose, this.frame, this.person);
    this.draw(fig);
    const t = pose.fps > 0 ? this.frame / pose.fps : NaN;
    const tText = Number.isFinite(t) ? `${t.toFixed(2)} s` : '–';
    this.root.dataset.frame = String(this.frame);
    this.root.dataset.frames = String(pose.frames);
    this.root.dataset.visible = String(fig.dots.length);
    this.readout.textContent = `frame ${this.frame} / ${pose.frames - 1}, t = ${tText} · ${fig.dots.length} points`;
    const summary = [fmtPart('body', fig.parts.body), fmtPart('left hand', fig.parts['left hand']), fmtPart('right hand', fig.parts['right hand'])].join(' · ');
    this.summary.textContent = summary;
    this.canvas.setAttribute(
      'aria-label',
      `Video landmarks of ${this.name}, frame ${this.frame} of ${pose.frames - 1} (t = ${tText}): ${summary}.`,
    );
    this.canvas.textContent = `Frame ${this.frame}: ${summary}.`;
  }

  /** Redraws the current frame (after a resize). */
  refresh() {
    if (this.pose) this.showPhase(this.phase);
  }

  draw(fig) {
    const pose = this.pose;
    const c = this.canvas;
    const { x0, y0, x1, y1 } = this.box;
    const dpr = window.devicePixelRatio || 1;
    const cssW = Math.max(120, c.clientWidth || 320);
    const w = Math.round(cssW * dpr);
    const h = Math.round((cssW * (y1 - y0) * dpr) / (x1 - x0));
    if (c.width !== w || c.height !== h) {
      c.width = w;
      c.height = h;
    }
    // One scale for x and y (aspect kept), image y down as the canvas's.
    const k = w / (x1 - x0);
    const ctx = c.getContext('2d');
    ctx.setTransform(k, 0, 0, k, -x0 * k, -y0 * k);
    ctx.fillStyle = '#dde2e8';
    ctx.fillRect(x0, y0, x1 - x0, y1 - y0);
    ctx.fillStyle = '#f7f8fa';
    ctx.fillRect(0, 0, pose.width, pose.height);
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.strokeStyle = '#aab3be';
    ctx.lineWidth = dpr;
    ctx.strokeRect(Math.round(-x0 * k) + 0.5, Math.round(-y0 * k) + 0.5, Math.round(pose.width * k), Math.round(pose.height * k));
    // Image pixels to canvas pixels.
    ctx.translate(-x0 * k, -y0 * k);
    ctx.lineCap = 'round';
    ctx.lineJoin = 'round';
    // Trails: the body wrists over the clip.
    ctx.globalAlpha = 0.22;
    ctx.lineWidth = 1.5 * dpr;
    for (const { side, runs } of this.trails) {
      ctx.strokeStyle = SIDE_COLOURS[side];
      for (const run of runs) {
        ctx.beginPath();
        run.forEach((p, i) => (i ? ctx.lineTo(p.x * k, p.y * k) : ctx.moveTo(p.x * k, p.y * k)));
        ctx.stroke();
      }
    }
    ctx.globalAlpha = 1;
    ctx.lineWidth = 2 * dpr;
    for (const s of fig.segments) {
      ctx.strokeStyle = SIDE_COLOURS[s.side];
      ctx.beginPath();
      ctx.moveTo(s.a.x * k, s.a.y * k);
      ctx.lineTo(s.b.x * k, s.b.y * k);
      ctx.stroke();
    }
    for (const d of fig.dots) {
      ctx.fillStyle = SIDE_COLOURS[d.side];
      ctx.beginPath();
      ctx.arc(d.x * k, d.y * k, (d.part === 'body' ? 3.5 : 2.2) * dpr, 0, 2 * Math.PI);
      ctx.fill();
    }
  }
}
