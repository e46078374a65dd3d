// The 3D view (three.js): the robot's links posed by the server's per-frame link poses, the robot's
// achieved elbows and wrists, and the demonstrator's arms as lines, moving together. A link is drawn
// from its collision mesh as the server simplified it for display (`GET /v1/robots/{id}/meshes`),
// or from its collision primitives when it has no mesh (or the meshes have not arrived, or the
// "proxies" box asks for the optimiser's capsules instead). Everything drawn comes from the server;
// nothing is computed here but display interpolation between consecutive path points.

import * as THREE from 'three';
import { OrbitControls } from '../vendor/three/addons/OrbitControls.js';

const HUMAN_COLOUR = 0xe67e22;
const ROBOT_COLOUR = 0x9aa7b8;
const HIGHLIGHT_COLOUR = 0xe0245e;

/** Reads a pose given as [x,y,z,qw,qx,qy,qz], {xyz, rpy}, {translation, rotation} or {position, quaternion}. */
export function parsePose(p) {
  const pos = new THREE.Vector3();
  const quat = new THREE.Quaternion();
  if (!p) return { pos, quat };
  if (Array.isArray(p) && p.length >= 7) {
    pos.set(p[0], p[1], p[2]);
    quat.set(p[4], p[5], p[6], p[3]); // three.js is (x, y, z, w)
    return { pos, quat: quat.normalize() };
  }
  const t = p.xyz || p.translation || p.position;
  if (t) pos.set(t[0], t[1], t[2]);
  const q = p.quat || p.rotation || p.quaternion;
  if (q && q.length === 4) quat.set(q[1], q[2], q[3], q[0]).normalize();
  else if (p.rpy) quat.setFromEuler(new THREE.Euler(p.rpy[0], p.rpy[1], p.rpy[2], 'ZYX'));
  return { pos, quat };
}

/** A mesh for one collision primitive, in the link frame (URDF convention: cylinders along z). */
function primitiveMesh(shape, material) {
  const kind = (shape.type || shape.kind || shape.shape || '').toLowerCase();
  let geom = null;
  let alongZ = false;
  if (kind === 'box' || kind === 'cuboid') {
    const s = shape.size || (shape.half_extents && shape.half_extents.map((v) => 2 * v));
    if (s) geom = new THREE.BoxGeometry(s[0], s[1], s[2]);
  } else if (kind === 'sphere' || kind === 'ball') {
    geom = new THREE.SphereGeometry(shape.radius, 20, 14);
  } else if (kind === 'cylinder') {
    const len = shape.length ?? (shape.half_height != null ? 2 * shape.half_height : undefined);
    geom = new THREE.CylinderGeometry(shape.radius, shape.radius, len, 20);
    alongZ = true;
  } else if (kind === 'capsule') {
    const len = shape.length ?? (shape.half_height != null ? 2 * shape.half_height : undefined);
    geom = new THREE.CapsuleGeometry(shape.radius, len, 6, 16);
    alongZ = true;
  }
  if (!geom) return null;
  const mesh = new THREE.Mesh(geom, material);
  const { pos, quat } = parsePose(shape.pose || shape.origin);
  const holder = new THREE.Group();
  holder.position.copy(pos);
  holder.quaternion.copy(quat);
  if (alongZ) mesh.rotation.x = Math.PI / 2; // three's cylinders run along y
  holder.add(mesh);
  return holder;
}

/**
 * A mesh from a display mesh of `GET /v1/robots/{id}/meshes` (`vertices` [x, y, z, ...] and
 * `triangles` [i, j, k, ...] flat, link frame), with normals computed here; null when empty.
 */
export function displayMesh(m, material) {
  const v = m?.vertices;
  const t = m?.triangles;
  if (!Array.isArray(v) || !Array.isArray(t) || v.length < 9 || t.length < 3) return null;
  const geom = new THREE.BufferGeometry();
  geom.setAttribute('position', new THREE.BufferAttribute(new Float32Array(v), 3));
  geom.setIndex(new THREE.BufferAttribute(v.length / 3 > 65535 ? new Uint32Array(t) : new Uint16Array(t), 1));
  geom.computeVertexNormals();
  geom.computeBoundingSphere();
  return new THREE.Mesh(geom, material);
}

/** The links of a robot document: `view.links`, `geometry.links` or `links`. */
export function robotLinks(robot) {
  const v = robot?.view || robot?.geometry || robot;
  return (v && Array.isArray(v.links) && v.links) || [];
}

/** Frees the GPU buffers of the geometries under `obj`. */
function disposeTree(obj) {
  obj.traverse((o) => o.geometry?.dispose());
}

export class View3D {
  constructor(container) {
    this.container = container;
    this.frame = 0; // current (fractional) path point
    this.renderedFrames = 0; // counts renders, for tests and for the reader's curiosity
    this.playing = false;
    this.speed = 1;
    this.onFrame = () => {};
    this.ok = true;
    try {
      this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    } catch (e) {
      this.ok = false;
      container.textContent = `The 3D view needs WebGL, which this browser does not offer (${e.message}).`;
      return;
    }
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    container.appendChild(this.renderer.domElement);
    this.renderer.domElement.setAttribute('aria-label', '3D view of the robot and the demonstrator');
    this.renderer.domElement.tabIndex = 0;

    THREE.Object3D.DEFAULT_UP.set(0, 0, 1);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xf4f6f8);
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.01, 20);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(1.6, 0.0, 0.75);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(0.25, 0, 0.35);
    this.controls.update();
    this.controls.addEventListener('change', () => this.render());

    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.4);
    sun.position.set(2, 1, 3);
    this.scene.add(sun);
    const grid = new THREE.GridHelper(1.6, 16, 0xb0b8c0, 0xd5dbe0);
    grid.rotation.x = Math.PI / 2;
    this.scene.add(grid);
    this.scene.add(new THREE.AxesHelper(0.15));

    this.robotGroup = new THREE.Group();
    this.scene.add(this.robotGroup);
    this.overlay = new THREE.Group();
    this.scene.add(this.overlay);

    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
    this.lastTick = performance.now();
    this.renderer.setAnimationLoop(() => this.tick());
  }

  resize() {
    if (!this.ok) return;
    const w = Math.max(200, this.container.clientWidth);
    const h = Math.max(200, this.container.clientHeight);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  /** Builds the robot's links from its document (once per robot). */
  setRobot(robot) {
    if (!this.ok) return;
    for (const g of this.robotGroup.children) disposeTree(g);
    this.robotGroup.clear();
    this.linkObjects = new Map();
    this.linkParts = new Map(); // name -> {proxies, mesh}: the link's two drawings
    this.materials = new Map();
    for (const link of robotLinks(robot)) {
      const name = link.name;
      const mat = new THREE.MeshStandardMaterial({
        color: ROBOT_COLOUR,
        transparent: true,
        opacity: 0.55,
        roughness: 0.7,
        depthWrite: false,
      });
      const group = new THREE.Group();
      group.name = name;
      const proxies = new THREE.Group();
      const shapes = link.shapes || link.collision || link.primitives || link.geometry || [];
      for (const s of Array.isArray(shapes) ? shapes : [shapes]) {
        const m = primitiveMesh(s, mat);
        if (m) proxies.add(m);
      }
      const mesh = new THREE.Group(); // filled by setMeshes
      group.add(proxies, mesh);
      // The meshes' facets are shaded flat: smooth normals over a clustered mesh show blotches.
      const meshMat = mat.clone();
      meshMat.flatShading = true;
      group.visible = false; // until the result says where it is
      this.robotGroup.add(group);
      this.linkObjects.set(name, group);
      this.linkParts.set(name, { proxies, mesh });
      this.materials.set(name, [mat, meshMat]);
    }
    this.linkNames = robotLinks(robot).map((l) => l.name);
    this.meshCount = 0;
    this.meshTriangles = 0;
    this.container.dataset.meshes = '0';
    this.container.dataset.meshTriangles = '0';
    this.showParts();
  }

  /**
   * Adds the links' display meshes (the document of `GET /v1/robots/{id}/meshes`) to the links of
   * the robot set by setRobot; they are drawn instead of those links' primitives. The number of
   * links drawn from a mesh, and their triangles, are kept on the container's `data-meshes` and
   * `data-mesh-triangles`.
   */
  setMeshes(doc) {
    if (!this.ok || !this.linkParts) return;
    let count = 0;
    let triangles = 0;
    for (const m of doc?.links || []) {
      const parts = this.linkParts.get(m.link);
      if (!parts) continue;
      const mesh = displayMesh(m, this.materials.get(m.link)[1]);
      if (!mesh) continue;
      disposeTree(parts.mesh);
      parts.mesh.clear();
      parts.mesh.add(mesh);
      count++;
      triangles += m.triangles.length / 3;
    }
    this.meshCount = count;
    this.meshTriangles = triangles;
    this.container.dataset.meshes = String(count);
    this.container.dataset.meshTriangles = String(triangles);
    this.showParts();
  }

  /** Draws the collision primitives (the optimiser's proxies) instead of the meshes, or not. */
  setShowProxies(on) {
    this.showProxies = !!on;
    this.showParts();
  }

  /** Per link: its mesh when it has one (and proxies are not asked for), else its primitives. */
  showParts() {
    if (!this.ok) return;
    for (const { proxies, mesh } of this.linkParts?.values() || []) {
      const hasMesh = mesh.children.length > 0;
      mesh.visible = hasMesh && !this.showProxies;
      proxies.visible = !mesh.visible;
    }
    this.render();
  }

  /**
   * Shows a result. `linkPoses`: per path point, per link (in the robot document's link order) a
   * pose, or null when the server gave none. `margin`: the clearance under which the closest pair
   * is highlighted.
   */
  setResult(outcome, linkPoses, margin) {
    if (!this.ok) return;
    this.outcome = outcome;
    this.linkPoses = linkPoses;
    this.margin = margin;
    this.n = outcome.times.length;
    this.duration = outcome.times[this.n - 1] - outcome.times[0] || 1;
    this.overlay.clear();
    for (const g of this.linkObjects?.values() || []) g.visible = !!linkPoses;
    const lineMat = new THREE.LineBasicMaterial({ color: HUMAN_COLOUR, linewidth: 2 });
    this.humanLines = ['l', 'r'].map(() => {
      const geom = new THREE.BufferGeometry();
      geom.setAttribute('position', new THREE.BufferAttribute(new Float32Array(9), 3));
      const line = new THREE.Line(geom, lineMat);
      this.overlay.add(line);
      return line;
    });
    const jointMat = new THREE.MeshBasicMaterial({ color: HUMAN_COLOUR });
    const robotMat = new THREE.MeshBasicMaterial({ color: 0x1f77b4 });
    const dot = new THREE.SphereGeometry(0.012, 12, 8);
    this.humanDots = Array.from({ length: 6 }, () => {
      const m = new THREE.Mesh(dot, jointMat);
      this.overlay.add(m);
      return m;
    });
    this.robotDots = Array.from({ length: 4 }, () => {
      const m = new THREE.Mesh(dot, robotMat);
      this.overlay.add(m);
      return m;
    });
    // Faint traces of the whole motion: human wrists dashed orange, robot wrists blue.
    for (const [key, colour] of [
      ['human', HUMAN_COLOUR],
      ['achieved', 0x1f77b4],
    ]) {
      for (const w of ['lw', 'rw']) {
        const pts = (outcome[key]?.[w] || []).map((p) => new THREE.Vector3(p[0], p[1], p[2]));
        if (pts.length < 2) continue;
        const geom = new THREE.BufferGeometry().setFromPoints(pts);
        this.overlay.add(new THREE.Line(geom, new THREE.LineBasicMaterial({ color: colour, transparent: true, opacity: 0.35 })));
      }
    }
    if (!this.framed) this.frame_(outcome);
    this.setFrame(0);
  }

  /** Points the camera at the motion (once: afterwards the user's own orbit is kept). */
  frame_(outcome) {
    const box = new THREE.Box3();
    for (const key of ['human', 'achieved']) {
      for (const k of ['lw', 'rw', 'le', 're']) for (const p of outcome[key]?.[k] || []) box.expandByPoint(new THREE.Vector3(p[0], p[1], p[2]));
    }
    if (box.isEmpty()) return;
    const c = box.getCenter(new THREE.Vector3());
    const size = box.getSize(new THREE.Vector3()).length();
    const d = Math.max(0.9, 1.6 * size);
    this.controls.target.copy(c);
    this.camera.position.set(c.x + d, c.y + 0.25 * d, c.z + 0.35 * d);
    this.controls.update();
    this.framed = true;
  }

  play() {
    this.playing = true;
    this.lastTick = performance.now();
  }

  pause() {
    this.playing = false;
  }

  /** Path point (fractional) at elapsed time `t` (s) from the start, by the result's own times. */
  frameAtTime(t) {
    const ts = this.outcome.times;
    const target = ts[0] + t;
    let i = 0;
    while (i < this.n - 2 && ts[i + 1] < target) i++;
    const f = ts[i + 1] > ts[i] ? (target - ts[i]) / (ts[i + 1] - ts[i]) : 0;
    return Math.min(this.n - 1, Math.max(0, i + f));
  }

  timeAtFrame(frame) {
    const ts = this.outcome.times;
    const i = Math.min(this.n - 2, Math.floor(frame));
    if (this.n < 2) return 0;
    return ts[i] + (frame - i) * (ts[i + 1] - ts[i]) - ts[0];
  }

  tick() {
    const now = performance.now();
    const dt = Math.min(0.1, (now - this.lastTick) / 1000);
    this.lastTick = now;
    if (this.playing && this.outcome) {
      let t = this.timeAtFrame(this.frame) + dt * this.speed;
      if (t > this.duration) t = 0; // loop
      this.setFrame(this.frameAtTime(t));
    }
  }

  setFrame(frame) {
    if (!this.outcome) return;
    this.frame = Math.min(this.n - 1, Math.max(0, frame));
    const i = Math.min(this.n - 2, Math.floor(this.frame));
    const f = this.n < 2 ? 0 : this.frame - i;
    const j = Math.min(this.n - 1, i + 1);
    const lerp = (arr) => {
      if (!arr || !arr[i]) return null;
      const a = arr[i];
      const b = arr[j] || a;
      return new THREE.Vector3(a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2]));
    };
    const h = this.outcome.human || {};
    const r = this.outcome.achieved || {};
    ['l', 'r'].forEach((s, k) => {
      const pts = [lerp(h[`${s}s`]), lerp(h[`${s}e`]), lerp(h[`${s}w`])].filter(Boolean);
      const attr = this.humanLines[k].geometry.getAttribute('position');
      pts.forEach((p, m) => attr.setXYZ(m, p.x, p.y, p.z));
      this.humanLines[k].geometry.setDrawRange(0, pts.length);
      attr.needsUpdate = true;
      this.humanLines[k].geometry.computeBoundingSphere();
      const hs = [lerp(h[`${s}e`]), lerp(h[`${s}w`]), lerp(h[`${s}s`])];
      hs.forEach((p, m) => {
        const d = this.humanDots[k * 3 + m];
        d.visible = !!p;
        if (p) d.position.copy(p);
      });
      [lerp(r[`${s}e`]), lerp(r[`${s}w`])].forEach((p, m) => {
        const d = this.robotDots[k * 2 + m];
        d.visible = !!p;
        if (p) d.position.copy(p);
      });
    });
    if (this.linkPoses && this.linkNames) {
      const pa = this.linkPoses[i];
      const pb = this.linkPoses[j] || pa;
      this.linkNames.forEach((name, l) => {
        const g = this.linkObjects.get(name);
        if (!g || !pa || !pa[l]) return;
        const A = parsePose(pa[l]);
        const B = parsePose(pb[l]);
        g.position.copy(A.pos).lerp(B.pos, f);
        g.quaternion.copy(A.quat).slerp(B.quat, f);
      });
    }
    this.highlight();
    this.render();
    this.onFrame(this.frame, this.timeAtFrame(this.frame));
  }

  /**
   * The closest pair at this path point, when the result says it: a per-point `clearance` list
   * ({distance, pair}) when present, else the result's overall minimum around the point where it
   * occurs. Returns {pair, distance} or null when the clearance is not under the margin here.
   */
  closestNow() {
    const o = this.outcome;
    const i = Math.round(this.frame);
    const per = o.clearance?.[i];
    if (per && Number.isFinite(per.distance)) {
      return per.distance < this.margin ? { pair: per.pair, distance: per.distance } : null;
    }
    const fz = o.feasibility;
    if (fz && Number.isFinite(fz.min_distance) && fz.min_distance < this.margin && Math.abs(this.frame - fz.min_distance_at) <= 0.75) {
      return { pair: fz.min_distance_pair, distance: fz.min_distance };
    }
    return null;
  }

  highlight() {
    const hit = this.closestNow();
    this.current = hit;
    for (const [name, mats] of this.materials || []) {
      const on = hit && hit.pair && hit.pair.includes(name);
      for (const mat of mats) {
        mat.color.setHex(on ? HIGHLIGHT_COLOUR : ROBOT_COLOUR);
        mat.opacity = on ? 0.9 : 0.55;
      }
    }
  }

  render() {
    if (!this.ok) return;
    this.renderer.render(this.scene, this.camera);
    this.renderedFrames++;
  }
}
