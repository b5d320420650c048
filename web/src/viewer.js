// Talon trajectory viewer.
//
// Bundled by esbuild into one classic IIFE script that `talon view` inlines
// into web/template.html, after a <script id="talon-data"
// type="application/json"> tag holding the "talon-view" JSON document.
//
// World frame: metres, z up. URL hash options (joined with '&'):
//   t=<seconds> | t=grasp   initial time
//   mask                    flat, unlit label colours for automated checks:
//                           object (255,0,0), gripper + end effector
//                           (0,255,0), everything else grey, white
//                           background, no paths, no antialiasing, no UI.
//   play                    start playing
// The page reports its state in document.body.dataset.status: "loading",
// then "ready" once the first frame is rendered, or "error: <message>".

import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { Line2 } from 'three/addons/lines/Line2.js';
import { LineMaterial } from 'three/addons/lines/LineMaterial.js';
import { LineGeometry } from 'three/addons/lines/LineGeometry.js';

// ---------------------------------------------------------------- status

function reportError(message) {
  if (typeof window.__talonReportError === 'function') {
    window.__talonReportError(message);
  } else if (document.body) {
    document.body.dataset.status = 'error: ' + message;
  }
}

function hasError() {
  return Array.isArray(window.__talonErrors) && window.__talonErrors.length > 0;
}

function markReady() {
  if (!hasError() && document.body) document.body.dataset.status = 'ready';
}

// ---------------------------------------------------------------- colours

const COLORS = {
  background: 0xf3f5f8,
  gridMajor: 0xb4bcc8,
  gridMinor: 0xd3d9e1,
  table: 0xc9b79c,
  obstacle: 0x8d99ab,
  object: 0xe0452c,
  body: 0x2f3640,
  arm: 0x4a5361,
  motor: 0x1e2329,
  rotor: 0x9fb3c8,
  link: 0x9aa4b2,
  joint: 0x5d6776,
  plate: 0x5a6b85,
  gripper: 0x22b14c,
  ee: 0x22b14c,
  graspMarker: 0xd4a017,
  taskBox: 0xd9822b,
  plannedPath: 0x1f6feb,
  plannedEe: 0x7cc4ff,
  flownPath: 0xf28c28,
  flownEe: 0xf7c07e,
  ghost: 0x1f6feb,
};

// Mask-mode colours: only the object is red and only the gripper is green;
// every other surface gets its own grey.
const MASK = {
  background: 0xffffff,
  table: 0xb0b0b0,
  obstacle: 0x909090,
  object: 0xff0000,
  body: 0x404040,
  arm: 0x505050,
  motor: 0x303030,
  rotor: 0xc8c8c8,
  link: 0x707070,
  joint: 0x606060,
  plate: 0x808080,
  gripper: 0x00ff00,
  ee: 0x00ff00,
};

// ---------------------------------------------------------------- options

// decodeURIComponent, or null for a malformed escape (a hash like "#t=%" is ignored, not fatal).
function decodePart(text) {
  try {
    return decodeURIComponent(text).trim();
  } catch (e) {
    return null;
  }
}

function parseHash(hash) {
  const opts = { t: null, mask: false, play: false };
  const text = (hash || '').replace(/^#/, '');
  for (const part of text.split('&')) {
    if (!part) continue;
    const eq = part.indexOf('=');
    const key = decodePart(eq < 0 ? part : part.slice(0, eq));
    const value = eq < 0 ? '' : decodePart(part.slice(eq + 1));
    if (key === null || value === null) continue;
    if (key === 'mask') opts.mask = value === '' || value === '1' || value === 'true';
    else if (key === 'play') opts.play = value === '' || value === '1' || value === 'true';
    else if (key === 't') {
      if (value === 'grasp') opts.t = 'grasp';
      else if (value !== '' && Number.isFinite(Number(value))) opts.t = Number(value);
    }
  }
  return opts;
}

// ---------------------------------------------------------------- data

function fail(message) {
  throw new Error(message);
}

function isVec3(v) {
  return Array.isArray(v) && v.length === 3 && v.every(Number.isFinite);
}

function readData() {
  const el = document.getElementById('talon-data');
  if (!el) fail('no <script id="talon-data"> element in the page');
  let data;
  try {
    data = JSON.parse(el.textContent);
  } catch (e) {
    fail('talon-data is not valid JSON: ' + e.message);
  }
  if (!data || data.format !== 'talon-view') fail('talon-data: format is not "talon-view"');
  if (data.version !== 1) fail('talon-data: unsupported version ' + data.version);
  if (!data.planned) fail('talon-data: no "planned" track');
  return data;
}

// A sampled track with linear interpolation in time (slerp for attitude).
class Track {
  constructor(raw, name) {
    this.name = name;
    if (!raw || !Array.isArray(raw.t) || raw.t.length < 1) fail(`${name}: "t" is missing or empty`);
    this.t = raw.t;
    const n = raw.t.length;
    for (let i = 1; i < n; ++i) {
      if (!(raw.t[i] >= raw.t[i - 1])) fail(`${name}: "t" is not increasing at sample ${i}`);
    }
    const need = (key, optional) => {
      const arr = raw[key];
      if (arr === undefined || arr === null) {
        if (optional) return null;
        fail(`${name}: "${key}" is missing`);
      }
      if (!Array.isArray(arr) || arr.length !== n) {
        fail(`${name}: "${key}" has ${Array.isArray(arr) ? arr.length : 'no'} samples, "t" has ${n}`);
      }
      return arr;
    };
    this.platform = need('platform');
    this.quat = need('quat', true);
    this.shoulders = need('shoulders', true);
    this.elbows = need('elbows', true);
    this.wrists = need('wrists', true);
    this.ee = need('ee');
    this.object = need('object', true);
    this.gripper = need('gripper', true);
    if (!isVec3(this.platform[0]) || !isVec3(this.ee[0])) fail(`${name}: positions must be [x,y,z]`);
    this.hasArm = !!(this.shoulders && this.elbows && this.wrists);
    this.start = this.t[0];
    this.end = this.t[n - 1];
  }

  // Sample index i and fraction f such that t ~ t[i] + f (t[i+1] - t[i]).
  locate(time) {
    const t = this.t;
    const n = t.length;
    if (n === 1 || time <= t[0]) return { i: 0, f: 0 };
    if (time >= t[n - 1]) return { i: n - 1, f: 0 };
    let lo = 0;
    let hi = n - 1;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (t[mid] <= time) lo = mid;
      else hi = mid;
    }
    const span = t[hi] - t[lo];
    return { i: lo, f: span > 0 ? (time - t[lo]) / span : 0 };
  }

  static lerp3(a, b, f, out) {
    return out.set(a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f, a[2] + (b[2] - a[2]) * f);
  }

  vec(arr, loc, out) {
    const a = arr[loc.i];
    const b = loc.f > 0 ? arr[loc.i + 1] : a;
    return Track.lerp3(a, b, loc.f, out);
  }

  vecK(arr, loc, k, out) {
    const a = arr[loc.i][k];
    const b = loc.f > 0 ? arr[loc.i + 1][k] : a;
    return Track.lerp3(a, b, loc.f, out);
  }

  attitude(loc, out) {
    if (!this.quat) return out.identity();
    const a = this.quat[loc.i];
    out.set(a[1], a[2], a[3], a[0]).normalize();
    if (loc.f > 0) {
      const b = this.quat[loc.i + 1];
      _q.set(b[1], b[2], b[3], b[0]).normalize();
      out.slerp(_q, loc.f);
    }
    return out;
  }

  // 0 = open .. 1 = closed.
  closure(loc, time, graspTime) {
    if (this.gripper) {
      const a = this.gripper[loc.i];
      const b = loc.f > 0 ? this.gripper[loc.i + 1] : a;
      return THREE.MathUtils.clamp(a + (b - a) * loc.f, 0, 1);
    }
    return Number.isFinite(graspTime) && time >= graspTime ? 1 : 0;
  }
}

const _q = new THREE.Quaternion();

// ---------------------------------------------------------------- geometry helpers

const Y_AXIS = new THREE.Vector3(0, 1, 0);
const Z_AXIS = new THREE.Vector3(0, 0, 1);

function makeMaterial(mask, color, maskColor, extra = {}) {
  if (mask) return new THREE.MeshBasicMaterial({ color: maskColor });
  return new THREE.MeshStandardMaterial({ color, roughness: 0.6, metalness: 0.1, ...extra });
}

// A mesh for a scene shape {type: box|cylinder|sphere, center_W_m, ...};
// cylinders are upright (axis along world z).
function makeShape(spec, material, what) {
  if (!spec || !isVec3(spec.center_W_m)) {
    console.warn(`talon viewer: ${what} has no center_W_m, skipped`);
    return null;
  }
  let geometry;
  let rotateToZ = false;
  const type = spec.type || 'box';
  if (type === 'box') {
    const h = spec.half_extents_m;
    if (!isVec3(h)) {
      console.warn(`talon viewer: ${what} box has no half_extents_m, skipped`);
      return null;
    }
    geometry = new THREE.BoxGeometry(2 * h[0], 2 * h[1], 2 * h[2]);
  } else if (type === 'cylinder') {
    // The trajectory file's primitives give half_extents_m (x the radius, z the half height).
    const h = isVec3(spec.half_extents_m) ? spec.half_extents_m : null;
    const r = h ? h[0] : spec.radius_m;
    const hh = h ? h[2] : spec.half_height_m;
    if (!(r > 0) || !(hh > 0)) {
      console.warn(`talon viewer: ${what} cylinder needs radius_m and half_height_m, skipped`);
      return null;
    }
    geometry = new THREE.CylinderGeometry(r, r, 2 * hh, 40);
    rotateToZ = true;
  } else if (type === 'sphere') {
    const r = isVec3(spec.half_extents_m) ? spec.half_extents_m[0] : spec.radius_m;
    if (!(r > 0)) {
      console.warn(`talon viewer: ${what} sphere needs radius_m, skipped`);
      return null;
    }
    geometry = new THREE.SphereGeometry(r, 32, 16);
  } else {
    console.warn(`talon viewer: ${what} has unknown type "${type}", skipped`);
    return null;
  }
  if (rotateToZ) geometry.rotateX(Math.PI / 2);
  const mesh = new THREE.Mesh(geometry, material);
  mesh.position.fromArray(spec.center_W_m);
  mesh.name = spec.name || what;
  return mesh;
}

// Half extents of a shape's axis-aligned bounding box.
function shapeHalfExtents(spec) {
  if (!spec) return new THREE.Vector3();
  if (spec.type === 'cylinder') return new THREE.Vector3(spec.radius_m, spec.radius_m, spec.half_height_m);
  if (spec.type === 'sphere') return new THREE.Vector3(spec.radius_m, spec.radius_m, spec.radius_m);
  const h = spec.half_extents_m;
  return isVec3(h) ? new THREE.Vector3(h[0], h[1], h[2]) : new THREE.Vector3();
}

// A unit-length cylinder along +y that can be stretched between two points.
class Rod {
  constructor(radius, material, segments = 12) {
    this.mesh = new THREE.Mesh(new THREE.CylinderGeometry(radius, radius, 1, segments), material);
  }

  set(a, b) {
    const d = _d.subVectors(b, a);
    const len = d.length();
    this.mesh.visible = len > 1e-9;
    if (!this.mesh.visible) return;
    this.mesh.position.addVectors(a, b).multiplyScalar(0.5);
    this.mesh.quaternion.setFromUnitVectors(Y_AXIS, d.divideScalar(len));
    this.mesh.scale.set(1, len, 1);
  }
}

const _d = new THREE.Vector3();

// ---------------------------------------------------------------- robot

class Robot {
  constructor(spec, mask) {
    const armLength = spec.arm_length_m > 0 ? spec.arm_length_m : 0.2;
    const rotorRadius = spec.rotor_radius_m > 0 ? spec.rotor_radius_m : 0.1;
    const bodyRadius = spec.body_radius_m > 0 ? spec.body_radius_m : 0.08;
    this.plateRadius = spec.plate_radius_m > 0 ? spec.plate_radius_m : 0.025;
    this.fingerLength = spec.finger_length_m > 0 ? spec.finger_length_m : 0.04;
    this.reach = armLength + rotorRadius;

    this.root = new THREE.Group();
    this.root.name = 'robot';

    // Platform, in the body frame (x forward, z up).
    const platform = new THREE.Group();
    platform.name = 'platform';
    this.platform = platform;
    const bodyMat = makeMaterial(mask, COLORS.body, MASK.body, { roughness: 0.45 });
    const armMat = makeMaterial(mask, COLORS.arm, MASK.arm);
    const motorMat = makeMaterial(mask, COLORS.motor, MASK.motor);
    const rotorMat = mask
      ? new THREE.MeshBasicMaterial({ color: MASK.rotor })
      : new THREE.MeshStandardMaterial({
        color: COLORS.rotor, transparent: true, opacity: 0.4, roughness: 0.3, depthWrite: false,
        side: THREE.DoubleSide,
      });

    const bodyHeight = Math.max(0.025, 0.35 * bodyRadius);
    const body = new THREE.Mesh(new THREE.CylinderGeometry(bodyRadius, bodyRadius * 0.9, bodyHeight, 32), bodyMat);
    body.rotation.x = Math.PI / 2;
    platform.add(body);
    const dome = new THREE.Mesh(
      new THREE.SphereGeometry(bodyRadius * 0.6, 24, 12, 0, Math.PI * 2, 0, Math.PI / 2), bodyMat);
    dome.rotation.x = Math.PI / 2;
    dome.position.z = bodyHeight / 2;
    dome.scale.set(1, 0.45, 1);
    platform.add(dome);
    // A nose mark on +x so heading is visible.
    const nose = new THREE.Mesh(new THREE.BoxGeometry(0.03, 0.012, 0.006),
      makeMaterial(mask, 0xe8eef5, MASK.arm));
    nose.position.set(bodyRadius * 0.85, 0, bodyHeight / 2 + 0.002);
    platform.add(nose);

    const armWidth = Math.max(0.01, 0.06 * armLength);
    const motorRadius = Math.max(0.012, 0.15 * rotorRadius);
    const motorHeight = 0.03;
    for (let k = 0; k < 4; ++k) {
      const angle = Math.PI / 4 + (k * Math.PI) / 2;
      const c = Math.cos(angle);
      const s = Math.sin(angle);
      const arm = new THREE.Mesh(new THREE.BoxGeometry(armLength, armWidth, armWidth * 0.7), armMat);
      arm.position.set((c * armLength) / 2, (s * armLength) / 2, 0);
      arm.rotation.z = angle;
      platform.add(arm);
      const motor = new THREE.Mesh(new THREE.CylinderGeometry(motorRadius, motorRadius, motorHeight, 20), motorMat);
      motor.rotation.x = Math.PI / 2;
      motor.position.set(c * armLength, s * armLength, motorHeight / 2 - armWidth * 0.35);
      platform.add(motor);
      const rotor = new THREE.Mesh(new THREE.CylinderGeometry(rotorRadius, rotorRadius, 0.003, 48), rotorMat);
      rotor.rotation.x = Math.PI / 2;
      rotor.position.set(c * armLength, s * armLength, motorHeight + 0.004 - armWidth * 0.35);
      rotor.renderOrder = 2;
      rotor.castShadow = false;
      rotor.userData.noShadow = true;
      platform.add(rotor);
    }
    this.root.add(platform);

    // Delta arm: three upper arms (shoulder -> elbow) and forearms (elbow -> wrist).
    const linkMat = makeMaterial(mask, COLORS.link, MASK.link, { metalness: 0.5, roughness: 0.35 });
    const jointMat = makeMaterial(mask, COLORS.joint, MASK.joint);
    const linkRadius = 0.0045;
    this.upper = [];
    this.fore = [];
    this.jointMeshes = [];
    const jointGeo = new THREE.SphereGeometry(linkRadius * 1.9, 12, 8);
    for (let k = 0; k < 3; ++k) {
      const u = new Rod(linkRadius * 1.3, linkMat);
      const f = new Rod(linkRadius, linkMat);
      this.upper.push(u);
      this.fore.push(f);
      this.root.add(u.mesh, f.mesh);
      for (let j = 0; j < 3; ++j) {
        const m = new THREE.Mesh(jointGeo, jointMat);
        this.jointMeshes.push(m);
        this.root.add(m);
      }
    }

    // End plate: a triangle through the three wrists.
    const plateMat = makeMaterial(mask, COLORS.plate, MASK.plate, { side: THREE.DoubleSide });
    plateMat.side = THREE.DoubleSide;
    this.plateGeometry = new THREE.BufferGeometry();
    this.plateGeometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(9), 3));
    this.plateGeometry.setIndex([0, 1, 2]);
    this.plate = new THREE.Mesh(this.plateGeometry, plateMat);
    this.plate.frustumCulled = false;
    this.root.add(this.plate);

    // Gripper (fingers, palm, stem) and the end-effector ball.
    const gripMat = makeMaterial(mask, COLORS.gripper, MASK.gripper, { roughness: 0.4 });
    this.fingerThickness = 0.006;
    this.fingerWidth = 0.022;
    this.fingers = [0, 1].map(() => {
      const m = new THREE.Mesh(new THREE.BoxGeometry(1, 1, 1), gripMat);
      this.root.add(m);
      return m;
    });
    this.palm = new THREE.Mesh(new THREE.BoxGeometry(1, 1, 1), gripMat);
    this.root.add(this.palm);
    this.stem = new Rod(0.004, gripMat);
    this.root.add(this.stem.mesh);
    const eeMat = mask
      ? new THREE.MeshBasicMaterial({ color: MASK.ee })
      : new THREE.MeshStandardMaterial({ color: COLORS.ee, emissive: COLORS.ee, emissiveIntensity: 0.35 });
    this.eeBall = new THREE.Mesh(new THREE.SphereGeometry(0.011, 20, 12), eeMat);
    this.root.add(this.eeBall);

    this.root.traverse((o) => {
      if (o.isMesh) {
        o.castShadow = !mask && !o.userData.noShadow;
        o.receiveShadow = false;
      }
    });

    this.gapOpen = 0.09;
    this.gapClosed = 0.04;
  }

  // Gripper opening between the finger pads from the object's size.
  setObjectSize(halfExtents) {
    const w = 2 * Math.min(halfExtents.x || 0.02, halfExtents.y || 0.02);
    this.gapClosed = Math.max(0.005, w);
    this.gapOpen = this.gapClosed + Math.max(0.04, 0.6 * w);
  }

  update(track, time, graspTime) {
    const loc = track.locate(time);
    const p = track.vec(track.platform, loc, _p);
    const q = track.attitude(loc, _quat);
    this.platform.position.copy(p);
    this.platform.quaternion.copy(q);
    const ee = track.vec(track.ee, loc, _ee);
    this.eeBall.position.copy(ee);

    // Delta links and plate.
    const plateCenter = _pc.set(0, 0, 0);
    const pos = this.plateGeometry.attributes.position;
    if (track.hasArm) {
      for (let k = 0; k < 3; ++k) {
        const s = track.vecK(track.shoulders, loc, k, _s);
        const e = track.vecK(track.elbows, loc, k, _e);
        const w = track.vecK(track.wrists, loc, k, _w);
        this.upper[k].set(s, e);
        this.fore[k].set(e, w);
        this.jointMeshes[3 * k].position.copy(s);
        this.jointMeshes[3 * k + 1].position.copy(e);
        this.jointMeshes[3 * k + 2].position.copy(w);
        pos.setXYZ(k, w.x, w.y, w.z);
        plateCenter.add(w);
      }
      plateCenter.multiplyScalar(1 / 3);
    } else {
      // No arm data: a plate centred above the end effector.
      plateCenter.copy(ee).addScaledVector(Z_AXIS, this.fingerLength);
      for (let k = 0; k < 3; ++k) {
        const a = (k * 2 * Math.PI) / 3;
        pos.setXYZ(k, plateCenter.x + this.plateRadius * Math.cos(a),
          plateCenter.y + this.plateRadius * Math.sin(a), plateCenter.z);
      }
      for (const r of [...this.upper, ...this.fore]) r.mesh.visible = false;
      for (const j of this.jointMeshes) j.visible = false;
    }
    pos.needsUpdate = true;
    this.plateGeometry.computeVertexNormals();
    this.plateGeometry.computeBoundingSphere();

    // Fingers hang along the plate -> end-effector axis, separated along
    // the body x axis projected onto the plane normal to that axis.
    const axis = _axis.subVectors(plateCenter, ee);
    const axisLen = axis.length();
    if (axisLen > 1e-6) axis.divideScalar(axisLen);
    else axis.copy(Z_AXIS);
    const sep = _sep.set(1, 0, 0).applyQuaternion(q);
    sep.addScaledVector(axis, -sep.dot(axis));
    if (sep.lengthSq() < 1e-8) {
      sep.set(1, 0, 0).addScaledVector(axis, -axis.x);
      if (sep.lengthSq() < 1e-8) sep.set(0, 1, 0);
    }
    sep.normalize();
    const side = _side.crossVectors(axis, sep).normalize();
    const basis = _basis.makeBasis(sep, axis, side);

    const closure = track.closure(loc, time, graspTime);
    const gap = this.gapOpen + (this.gapClosed - this.gapOpen) * closure;
    const L = this.fingerLength;
    const below = 0.3 * L; // fingertips reach a bit below the grasp point
    const top = L - below;
    for (let k = 0; k < 2; ++k) {
      const f = this.fingers[k];
      const sign = k === 0 ? 1 : -1;
      f.position.copy(ee)
        .addScaledVector(sep, sign * (gap / 2 + this.fingerThickness / 2))
        .addScaledVector(axis, (top - below) / 2);
      f.quaternion.setFromRotationMatrix(basis);
      f.scale.set(this.fingerThickness, L, this.fingerWidth);
    }
    const palmWidth = gap + 2 * this.fingerThickness;
    this.palm.position.copy(ee).addScaledVector(axis, top + this.fingerThickness / 2);
    this.palm.quaternion.setFromRotationMatrix(basis);
    this.palm.scale.set(palmWidth, this.fingerThickness, this.fingerWidth);
    const palmTop = _pt.copy(ee).addScaledVector(axis, top + this.fingerThickness);
    if (axisLen > top + this.fingerThickness + 1e-4) this.stem.set(palmTop, plateCenter);
    else this.stem.mesh.visible = false;
  }
}

const _p = new THREE.Vector3();
const _ee = new THREE.Vector3();
const _s = new THREE.Vector3();
const _e = new THREE.Vector3();
const _w = new THREE.Vector3();
const _pc = new THREE.Vector3();
const _pt = new THREE.Vector3();
const _axis = new THREE.Vector3();
const _sep = new THREE.Vector3();
const _side = new THREE.Vector3();
const _basis = new THREE.Matrix4();
const _quat = new THREE.Quaternion();

// ---------------------------------------------------------------- paths

function pathLine(points, color, width, lineMaterials, dashed = false) {
  const flat = [];
  for (const p of points) flat.push(p[0], p[1], p[2]);
  if (flat.length < 6) return null;
  const geometry = new LineGeometry();
  geometry.setPositions(flat);
  const material = new LineMaterial({
    color, linewidth: width, worldUnits: false, dashed, dashSize: 0.03, gapSize: 0.02,
    transparent: true, opacity: 0.95,
  });
  lineMaterials.push(material);
  const line = new Line2(geometry, material);
  if (dashed) line.computeLineDistances();
  line.renderOrder = 1;
  return line;
}

// ---------------------------------------------------------------- camera fit

// Distance along `back` (unit vector from the target towards the camera)
// at which every point of `box` lies inside the view frustum.
function fitDistance(box, center, back, up, vfov, aspect, margin) {
  const right = new THREE.Vector3().crossVectors(up, back).normalize();
  const upv = new THREE.Vector3().crossVectors(back, right).normalize();
  const tanV = Math.tan(THREE.MathUtils.degToRad(vfov) / 2) / margin;
  const tanH = tanV * aspect;
  let dist = 0;
  const c = new THREE.Vector3();
  for (let i = 0; i < 8; ++i) {
    c.set(i & 1 ? box.max.x : box.min.x, i & 2 ? box.max.y : box.min.y, i & 4 ? box.max.z : box.min.z).sub(center);
    const depth = c.dot(back);
    dist = Math.max(dist, depth + Math.abs(c.dot(right)) / tanH, depth + Math.abs(c.dot(upv)) / tanV);
  }
  return dist;
}

// ---------------------------------------------------------------- UI helpers

function fmt(t) {
  return (Math.abs(t) < 0.005 ? 0 : t).toFixed(2);
}

function el(id) {
  return document.getElementById(id);
}

// ---------------------------------------------------------------- main

function main() {
  THREE.Object3D.DEFAULT_UP.set(0, 0, 1);
  const data = readData();
  const opts = parseHash(window.location.hash);
  const mask = opts.mask;
  if (mask) document.body.classList.add('mask');

  const planned = new Track(data.planned, 'planned');
  const flown = data.flown ? new Track(data.flown, 'flown') : null;
  const active = flown || planned;
  const graspTime = Number.isFinite(data.grasp_time) ? data.grasp_time : null;

  const tStart = Math.min(0, planned.start, flown ? flown.start : 0);
  const tEnd = Math.max(planned.end, flown ? flown.end : planned.end);
  const duration = tEnd;

  // Renderer.
  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({ antialias: !mask, preserveDrawingBuffer: mask });
  } catch (e) {
    fail('WebGL is not available: ' + (e && e.message ? e.message : e));
  }
  renderer.setPixelRatio(mask ? 1 : Math.min(window.devicePixelRatio || 1, 2));
  renderer.setSize(window.innerWidth, window.innerHeight);
  renderer.outputColorSpace = THREE.SRGBColorSpace;
  if (!mask) {
    renderer.shadowMap.enabled = true;
    renderer.shadowMap.type = THREE.PCFShadowMap;
  }
  const container = el('viewport') || document.body;
  container.appendChild(renderer.domElement);

  const scene = new THREE.Scene();
  scene.background = new THREE.Color(mask ? MASK.background : COLORS.background);

  const sceneSpec = data.scene || {};
  const groundZ = Number.isFinite(sceneSpec.ground_z_m) ? sceneSpec.ground_z_m : 0;

  // Bounding box of everything the camera should frame.
  const frame = new THREE.Box3();
  const tmp = new THREE.Vector3();
  const addPoints = (arr, pad) => {
    if (!arr) return;
    for (const p of arr) {
      tmp.fromArray(p);
      frame.expandByPoint(tmp);
      if (pad) {
        // The rotors reach out sideways; little above and below the body.
        frame.expandByPoint(tmp.clone().add(new THREE.Vector3(pad, pad, 0.1)));
        frame.expandByPoint(tmp.clone().sub(new THREE.Vector3(pad, pad, 0.1)));
      }
    }
  };

  // Static scene: tables, obstacles.
  const addStatic = (spec, color, maskColor, what) => {
    const mesh = makeShape(spec, makeMaterial(mask, color, maskColor, { roughness: 0.8 }), what);
    if (!mesh) return null;
    mesh.castShadow = !mask;
    mesh.receiveShadow = !mask;
    scene.add(mesh);
    mesh.geometry.computeBoundingBox();
    frame.union(mesh.geometry.boundingBox.clone().translate(mesh.position));
    return mesh;
  };
  (sceneSpec.tables || []).forEach((s, i) => addStatic(s, COLORS.table, MASK.table, `table ${i}`));
  (sceneSpec.obstacles || []).forEach((s, i) => addStatic(s, COLORS.obstacle, MASK.obstacle, `obstacle ${i}`));
  // The boxes the condition places (the gate's bars, the basket): oriented boxes.
  (data.task_boxes || []).forEach((b, i) => {
    if (!isVec3(b.center_W_m) || !isVec3(b.half_m) || !Array.isArray(b.axes_W) || b.axes_W.length !== 3) {
      console.warn(`talon viewer: task box ${i} is malformed, skipped`);
      return;
    }
    const mesh = addStatic({ type: 'box', center_W_m: b.center_W_m, half_extents_m: b.half_m },
      COLORS.taskBox, MASK.obstacle, `task box ${i}`);
    if (!mesh) return;
    const [x, y, z] = b.axes_W.map((a) => new THREE.Vector3(a[0], a[1], a[2]));
    mesh.quaternion.setFromRotationMatrix(new THREE.Matrix4().makeBasis(x, y, z));
  });

  // The object.
  // The grasp's object on its table, or the throw's ball where the gripper holds it at the start.
  let objectSpec = sceneSpec.object || null;
  if (!objectSpec && data.ball_radius_m > 0 && planned.ee && planned.ee.length > 0)
    objectSpec = { type: 'sphere', center_W_m: planned.ee[0], radius_m: data.ball_radius_m };
  let objectMesh = null;
  if (objectSpec) {
    objectMesh = addStatic(objectSpec, COLORS.object, MASK.object, 'object');
    if (objectMesh && !mask) objectMesh.material.roughness = 0.5;
  }
  const objectHome = objectMesh ? objectMesh.position.clone() : new THREE.Vector3();

  // A mission's objects (talon mission): one box each, moved along its recorded centres.
  const OBJECT_COLORS = [0xd83a3a, 0x3a72d8, 0x3aa55a, 0xe69a1a, 0x9a4fd0, 0x3ab5b5];
  const objectsT = Array.isArray(data.objects_t) ? data.objects_t : [];
  const missionObjects = [];
  (Array.isArray(data.objects) ? data.objects : []).forEach((o, i) => {
    if (!Array.isArray(o.centres) || o.centres.length !== objectsT.length || o.centres.length < 1 ||
        !isVec3(o.centres[0]) || !isVec3(o.half_extents_m)) {
      console.warn(`talon viewer: mission object ${i} is malformed, skipped`);
      return;
    }
    const mesh = addStatic({ type: 'box', center_W_m: o.centres[0], half_extents_m: o.half_extents_m },
      OBJECT_COLORS[i % OBJECT_COLORS.length], MASK.object, `object ${o.name}`);
    if (mesh) missionObjects.push({ mesh, centres: o.centres });
  });
  const placeObjects = (time) => {
    if (missionObjects.length === 0) return;
    const n = objectsT.length;
    let lo = 0;
    let hi = n - 1;
    if (time <= objectsT[0]) hi = 0;
    else if (time >= objectsT[n - 1]) lo = n - 1;
    else {
      while (hi - lo > 1) {
        const mid = (lo + hi) >> 1;
        if (objectsT[mid] <= time) lo = mid; else hi = mid;
      }
    }
    const f = hi > lo ? (time - objectsT[lo]) / (objectsT[hi] - objectsT[lo]) : 0;
    for (const o of missionObjects) {
      const a = o.centres[lo];
      const b = o.centres[Math.max(lo, hi)];
      o.mesh.position.set(a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2]));
    }
  };

  // Robot.
  const robot = new Robot(data.robot || {}, mask);
  robot.setObjectSize(shapeHalfExtents(objectSpec));
  scene.add(robot.root);

  // Paths and the grasp marker.
  const lineMaterials = [];
  const reach = robot.reach;
  addPoints(planned.platform, reach);
  addPoints(planned.ee);
  if (flown) {
    addPoints(flown.platform, reach);
    addPoints(flown.ee);
    addPoints(flown.object);
  }
  if (frame.isEmpty()) frame.set(new THREE.Vector3(-1, -1, 0), new THREE.Vector3(1, 1, 1));
  frame.min.z = Math.min(frame.min.z, groundZ);

  let ghost = null;
  const replanLines = [];  // {t: switch time, line}
  if (!mask) {
    const add = (line) => line && scene.add(line);
    add(pathLine(planned.platform, COLORS.plannedPath, 3, lineMaterials));
    add(pathLine(planned.ee, COLORS.plannedEe, 2, lineMaterials));
    if (flown) {
      add(pathLine(flown.platform, COLORS.flownPath, 3, lineMaterials));
      if (Array.isArray(data.legs) && data.legs.length > 0) {
        // A mission: the flown end-effector path in one colour per leg (grasps warm, places cool).
        const warm = [0xf7c07e, 0xe8833a, 0xd9534f];
        const cool = [0x7ec8f7, 0x3a8ee8, 0x5b6fd9];
        data.legs.forEach((leg, k) => {
          const points = flown.ee.filter((_, i) => flown.t[i] >= leg.t_start && flown.t[i] <= leg.t_end);
          const palette = leg.kind === 'place' ? cool : warm;
          add(pathLine(points, palette[Math.floor(k / 2) % palette.length], 2.5, lineMaterials));
        });
      } else {
        add(pathLine(flown.ee, COLORS.flownEe, 2, lineMaterials));
      }
      // A moving object's replanning: each switched-in end-effector path, shown from its
      // switch on and fading as newer plans replace it (setTime).
      if (Array.isArray(data.replans)) {
        for (const r of data.replans) {
          const line = pathLine(r.ee, COLORS.plannedEe, 1.5, lineMaterials);
          if (!line) continue;
          line.visible = false;
          scene.add(line);
          replanLines.push({ t: r.t, line });
        }
      }
      // Ghost of the planned platform and end effector at the current time.
      const ghostMat = new THREE.MeshBasicMaterial({
        color: COLORS.ghost, transparent: true, opacity: 0.35, depthWrite: false,
      });
      ghost = {
        platform: new THREE.Mesh(new THREE.SphereGeometry(0.03, 16, 10), ghostMat),
        ee: new THREE.Mesh(new THREE.SphereGeometry(0.012, 12, 8), ghostMat),
      };
      scene.add(ghost.platform, ghost.ee);
    }
    if (graspTime !== null) {
      const g = planned.vec(planned.ee, planned.locate(graspTime), new THREE.Vector3());
      const ringMat = new THREE.MeshBasicMaterial({ color: COLORS.graspMarker });
      const ring = new THREE.Mesh(new THREE.TorusGeometry(0.055, 0.0035, 8, 48), ringMat);
      ring.position.copy(g);
      scene.add(ring);
      const pin = new THREE.Mesh(new THREE.OctahedronGeometry(0.012), ringMat);
      pin.position.copy(g);
      pin.position.z += 0.085;
      scene.add(pin);
    }

    // Ground: a shadow-catching plane plus a metre grid.
    const size = frame.getSize(new THREE.Vector3());
    const centre = frame.getCenter(new THREE.Vector3());
    const half = Math.ceil(Math.max(size.x, size.y) / 2 + 1);
    const groundSize = 2 * half;
    const ground = new THREE.Mesh(new THREE.PlaneGeometry(groundSize * 8, groundSize * 8),
      new THREE.ShadowMaterial({ color: 0x1d2a3a, opacity: 0.16 }));
    ground.position.set(Math.round(centre.x), Math.round(centre.y), groundZ - 0.001);
    ground.receiveShadow = true;
    scene.add(ground);
    const grid = new THREE.GridHelper(groundSize, groundSize * 4, COLORS.gridMajor, COLORS.gridMinor);
    grid.rotation.x = Math.PI / 2;
    grid.position.set(Math.round(centre.x), Math.round(centre.y), groundZ);
    grid.material.transparent = true;
    grid.material.opacity = 0.7;
    scene.add(grid);
    const axes = new THREE.AxesHelper(0.25);
    axes.position.set(Math.round(centre.x) - half + 0.25, Math.round(centre.y) - half + 0.25, groundZ + 0.002);
    scene.add(axes);

    const far = frame.getBoundingSphere(new THREE.Sphere()).radius;
    scene.fog = new THREE.Fog(COLORS.background, far * 3, far * 7);

    // Lights.
    scene.add(new THREE.HemisphereLight(0xffffff, 0x9aa5b1, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 2.2);
    const radius = frame.getBoundingSphere(new THREE.Sphere()).radius;
    sun.position.copy(centre).add(new THREE.Vector3(0.6, -0.9, 2.0).normalize().multiplyScalar(radius * 3));
    sun.target.position.copy(centre);
    sun.castShadow = true;
    sun.shadow.mapSize.set(2048, 2048);
    const sc = sun.shadow.camera;
    sc.left = -radius;
    sc.right = radius;
    sc.top = radius;
    sc.bottom = -radius;
    sc.near = radius * 0.5;
    sc.far = radius * 6;
    sun.shadow.bias = -0.0005;
    sun.shadow.normalBias = 0.01;
    scene.add(sun, sun.target);
  }

  // Camera: a fixed framing of the whole scene and both paths, looking
  // across the longer horizontal extent, from slightly above.
  const aspect = window.innerWidth / Math.max(1, window.innerHeight);
  const camera = new THREE.PerspectiveCamera(35, aspect, 0.01, 100);
  camera.up.set(0, 0, 1);
  const target = frame.getCenter(new THREE.Vector3());
  const size = frame.getSize(new THREE.Vector3());
  const back = size.x >= size.y ? new THREE.Vector3(0.3, -1, 0.5) : new THREE.Vector3(1, 0.3, 0.5);
  back.normalize();
  const dist = fitDistance(frame, target, back, camera.up, camera.fov, aspect, 1.06);
  camera.position.copy(target).addScaledVector(back, dist);
  camera.near = Math.max(0.005, dist / 200);
  camera.far = dist * 20;
  camera.lookAt(target);
  camera.updateProjectionMatrix();

  let needsRender = true;
  const requestRender = () => {
    needsRender = true;
  };

  let controls = null;
  if (!mask) {
    controls = new OrbitControls(camera, renderer.domElement);
    controls.target.copy(target);
    controls.enableDamping = false;
    controls.update();
    controls.addEventListener('change', requestRender);
  }

  // Time.
  let time = tStart;
  let playing = false;
  const slider = el('slider');
  const label = el('time');
  const playButton = el('play');
  const graspButton = el('grasp');
  if (graspButton && typeof data.key_time_name === 'string') {
    graspButton.textContent = data.key_time_name;
    graspButton.title = `Jump to the ${data.key_time_name} time (g)`;
  }
  const status = el('outcome');
  const titleEl = el('title');

  if (slider) {
    slider.min = String(tStart);
    slider.max = String(tEnd);
    slider.step = '0.01';
  }

  const setTime = (t) => {
    const v = Number(t);
    if (!Number.isFinite(v)) return;
    time = THREE.MathUtils.clamp(v, tStart, tEnd);
    robot.update(active, time, graspTime);
    if (objectMesh) {
      if (flown && flown.object) flown.vec(flown.object, flown.locate(time), objectMesh.position);
      else objectMesh.position.copy(objectHome);
    }
    placeObjects(time);
    // Replanned paths: hidden before their switch, fading over the next half second.
    for (const r of replanLines) {
      const age = time - r.t;
      r.line.visible = age >= 0;
      if (age >= 0) r.line.material.opacity = 0.9 * Math.exp(-age / 0.15);
    }
    if (ghost) {
      const loc = planned.locate(time);
      planned.vec(planned.platform, loc, ghost.platform.position);
      planned.vec(planned.ee, loc, ghost.ee.position);
    }
    if (slider) slider.value = String(time);
    if (label) label.textContent = `t = ${fmt(time)} s / ${fmt(duration)} s`;
    requestRender();
  };

  const setPlaying = (on) => {
    playing = on;
    if (on && time >= tEnd - 1e-6) setTime(tStart);
    if (playButton) {
      playButton.textContent = on ? '\u275a\u275a' : '\u25b6';
      playButton.title = on ? 'Pause (space)' : 'Play (space)';
      playButton.setAttribute('aria-label', on ? 'pause' : 'play');
    }
  };

  if (playButton) playButton.addEventListener('click', () => setPlaying(!playing));
  if (slider) {
    slider.addEventListener('input', () => {
      setPlaying(false);
      setTime(slider.value);
    });
  }
  if (graspButton) {
    if (graspTime === null) graspButton.disabled = true;
    graspButton.addEventListener('click', () => {
      setPlaying(false);
      if (graspTime !== null) setTime(graspTime);
    });
  }
  window.addEventListener('keydown', (ev) => {
    const tag = ev.target && ev.target.tagName;
    // Focused buttons and the slider handle their own keys.
    if (tag === 'INPUT' || tag === 'TEXTAREA' || (tag === 'BUTTON' && ev.code === 'Space')) return;
    if (ev.code === 'Space') {
      ev.preventDefault();
      setPlaying(!playing);
    } else if (ev.key === 'g' && graspTime !== null) {
      setPlaying(false);
      setTime(graspTime);
    } else if (ev.key === 'ArrowRight' || ev.key === 'ArrowLeft') {
      ev.preventDefault();
      setPlaying(false);
      setTime(time + (ev.key === 'ArrowRight' ? 0.01 : -0.01) * (ev.shiftKey ? 10 : 1));
    }
  });

  if (titleEl) titleEl.textContent = data.title || '';
  if (status) {
    const parts = [];
    if (graspTime !== null) parts.push(`t_g = ${fmt(graspTime)} s`);
    parts.push(flown ? 'showing the flown rollout' : 'showing the plan');
    const o = data.outcome;
    if (o && typeof o === 'object') {
      const mark = (k) => `${k} ${o[k] ? '\u2713' : '\u2717'}`;
      const events = Array.isArray(data.events) ? data.events : ['contact', 'lift', 'complete'];
      parts.push(events.map(mark).join('  '));
      if (o.failure && o.failure !== 'none') parts.push(`failure: ${o.failure}`);
    }
    status.textContent = parts.join(' \u00b7 ');
  }
  const legendFlown = el('legend-flown');
  if (legendFlown && !flown) legendFlown.classList.add('absent');

  const onResize = () => {
    const w = window.innerWidth;
    const h = Math.max(1, window.innerHeight);
    renderer.setSize(w, h);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    const res = renderer.getDrawingBufferSize(new THREE.Vector2());
    for (const m of lineMaterials) m.resolution.copy(res);
    requestRender();
  };
  window.addEventListener('resize', onResize);
  onResize();

  const applyHash = () => {
    const o = parseHash(window.location.hash);
    if (o.t === 'grasp' && graspTime !== null) setTime(graspTime);
    else if (typeof o.t === 'number') setTime(o.t);
    else setTime(tStart);
    return o;
  };
  applyHash();
  window.addEventListener('hashchange', () => {
    setPlaying(false);
    applyHash();
  });

  window.talonViewer = {
    setTime,
    getTime: () => time,
    play: () => setPlaying(true),
    pause: () => setPlaying(false),
    duration,
    startTime: tStart,
    graspTime,
  };

  let last = null;
  let first = true;
  const tick = (now) => {
    requestAnimationFrame(tick);
    if (playing) {
      if (last !== null) {
        const next = time + Math.min(0.1, (now - last) / 1000);
        setTime(next);
        if (next >= tEnd) setPlaying(false);
      }
      last = now;
    } else {
      last = null;
    }
    if (!needsRender) return;
    needsRender = false;
    renderer.render(scene, camera);
    if (first) {
      first = false;
      markReady();
    }
  };
  setPlaying(opts.play);
  requestAnimationFrame(tick);
}

try {
  main();
} catch (e) {
  reportError(e && e.message ? e.message : String(e));
  if (typeof console !== 'undefined') console.error(e);
}
