// armtrack viewer, the 3-D scene: renderer, the room with its table, the mannequin and the
// tracked arm (upper arm, forearm with the prosthesis, split hook), the orbit camera and the
// adaptive resolution. Frames: the stream's body frame (x right, y forward, z up, m) maps to
// three.js (x, z, −y); everything lives in `world` (xr.js anchors it to the headset in VR).
import * as THREE from '/vendor/three/build/three.module.js';

// ---------------------------------------------------------------------------------------------
// Frames. Stream: body frame, x right, y forward, z up (m), quaternions w,x,y,z segment → body.
// three.js: x right, y up, z toward the viewer. Body (x, y, z) → three (x, z, −y) is a proper
// rotation, so a quaternion's vector part maps like a vector.
export const toThree = (v) => new THREE.Vector3(v[0], v[2], -v[1]);
export const quatToThree = (q) => new THREE.Quaternion(q[1], q[3], -q[2], q[0]);
export const toBody = (v) => [v.x, -v.z, v.y];

// ---------------------------------------------------------------------------------------------
// Renderer and lights. Software-rendered browsers (and a headset's GPU budget) are fill-rate
// bound: no shadow maps, no MSAA, unlit (MeshBasic) large surfaces, Lambert shading for the
// small parts; the resolution adapts to hold the frame rate (adaptResolution).
const container = document.getElementById('scene');
export const renderer = new THREE.WebGLRenderer({ antialias: false });
const MAX_PIXEL_RATIO = Math.min(window.devicePixelRatio || 1, 2);
// ?pixel_ratio=R fixes the resolution (no adaptation).
const FIXED_PIXEL_RATIO = parseFloat(new URLSearchParams(location.search).get('pixel_ratio')) || 0;
renderer.setPixelRatio(FIXED_PIXEL_RATIO || MAX_PIXEL_RATIO);
renderer.xr.enabled = true;
container.appendChild(renderer.domElement);

export const scene = new THREE.Scene();
scene.background = new THREE.Color(0x1b2633);
export const camera = new THREE.PerspectiveCamera(45, 1, 0.05, 50);
// Everything but the lights: the room, the patient and the exercise, in the three.js frame of
// the body (origin at the right shoulder). In VR, xr.js moves this group to the headset's pose.
export const world = new THREE.Group();
scene.add(world);

scene.add(new THREE.HemisphereLight(0xdfeaff, 0x4a4a54, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(1.0, 3, 2.0);
scene.add(sun);

export const SHOULDER_HEIGHT = 1.42;  // m above the floor, for the room and the mannequin
/// The drawn table top lies this far below the table plane of the engine (the plane of the hook
/// tip resting on the table, docs/training.md), so that a resting hook touches the objects.
export const TABLE_DROP = 0.025;

export const mat = {
  body: new THREE.MeshLambertMaterial({ color: 0x7d8ea3 }),
  skin: new THREE.MeshLambertMaterial({ color: 0xe2b08f }),
  socket: new THREE.MeshLambertMaterial({ color: 0xd9cdb4 }),
  strap: new THREE.MeshLambertMaterial({ color: 0x3a4654 }),
  metal: new THREE.MeshPhongMaterial({ color: 0xc4ccd4, specular: 0xffffff, shininess: 60 }),
  sensor: new THREE.MeshLambertMaterial({ color: 0x2f80ed }),
  // Table-top mode: the upper arm carries no sensor and is not tracked — drawn faded.
  untracked: new THREE.MeshLambertMaterial({ color: 0xe2b08f, transparent: true, opacity: 0.35,
                                             depthWrite: false }),
  pad: new THREE.MeshLambertMaterial({ color: 0x4a5563 }),
};

// Static parts are merged into one mesh per material kind (vertex colours): a software renderer
// pays per draw call, and the mannequin alone is twenty parts.
const baked = new THREE.MeshLambertMaterial({ vertexColors: true });
const bakedFlat = new THREE.MeshBasicMaterial({ vertexColors: true });
/// One mesh of `meshes` (descendants of `root`), in root's frame, each vertex coloured by its
/// mesh's material.
function mergeMeshes(meshes, root, material) {
  root.updateMatrixWorld(true);
  const inv = new THREE.Matrix4().copy(root.matrixWorld).invert();
  const pos = [];
  const nor = [];
  const col = [];
  const m = new THREE.Matrix4();
  const nm = new THREE.Matrix3();
  const v = new THREE.Vector3();
  for (const mesh of meshes) {
    const g = mesh.geometry.index ? mesh.geometry.toNonIndexed() : mesh.geometry;
    m.multiplyMatrices(inv, mesh.matrixWorld);
    nm.getNormalMatrix(m);
    const p = g.attributes.position;
    const n = g.attributes.normal;
    const c = mesh.material.color;
    for (let i = 0; i < p.count; i++) {
      v.fromBufferAttribute(p, i).applyMatrix4(m);
      pos.push(v.x, v.y, v.z);
      v.fromBufferAttribute(n, i).applyMatrix3(nm).normalize();
      nor.push(v.x, v.y, v.z);
      col.push(c.r, c.g, c.b);
    }
  }
  const geo = new THREE.BufferGeometry();
  geo.setAttribute('position', new THREE.Float32BufferAttribute(pos, 3));
  geo.setAttribute('normal', new THREE.Float32BufferAttribute(nor, 3));
  geo.setAttribute('color', new THREE.Float32BufferAttribute(col, 3));
  return new THREE.Mesh(geo, material);
}
/// Replaces the meshes among `group`'s direct children for which `pick` holds by one merged
/// mesh (returned; userData copied from `tag`).
function mergeChildren(group, material, pick = () => true, tag = {}) {
  const meshes = group.children.filter((o) => o.isMesh && pick(o));
  if (!meshes.length) return null;
  const merged = mergeMeshes(meshes, group, material);
  Object.assign(merged.userData, tag);
  for (const mesh of meshes) group.remove(mesh);
  group.add(merged);
  return merged;
}

// The room: floor, walls, a table in front of the patient (its height follows the workspace,
// setTable), all unlit.
const room = new THREE.Group();
world.add(room);
function flat(w, h, color) {
  return new THREE.Mesh(new THREE.PlaneGeometry(w, h), new THREE.MeshBasicMaterial({ color }));
}
{
  const floor = flat(6, 6, 0x2a3544);
  floor.rotation.x = -Math.PI / 2;
  floor.position.set(0, -SHOULDER_HEIGHT, -1);
  room.add(floor);
  const grid = new THREE.GridHelper(6, 12, 0x3b4b5e, 0x334254);
  grid.position.set(0, -SHOULDER_HEIGHT + 0.002, -1);
  room.add(grid);
  const wallH = 2.6;
  const back = flat(6, wallH, 0x3a4a5c);  // the wall the patient faces
  back.position.set(0, -SHOULDER_HEIGHT + wallH / 2, -4);
  room.add(back);
  for (const side of [-1, 1]) {
    const w = flat(6, wallH, 0x334354);
    w.rotation.y = -side * Math.PI / 2;
    w.position.set(side * 3, -SHOULDER_HEIGHT + wallH / 2, -1);
    room.add(w);
  }
  const skirting = flat(6, 0.08, 0x25303d);
  skirting.position.set(0, -SHOULDER_HEIGHT + 0.04, -3.99);
  room.add(skirting);
  mergeChildren(room, bakedFlat, (o) => o !== grid);
}
const table = new THREE.Group();
room.add(table);
const tableTopMat = new THREE.MeshLambertMaterial({ color: 0xb08a62 });
const tableLegMat = new THREE.MeshBasicMaterial({ color: 0x6b5038 });
/// Builds the table for a workspace (docs/training.md): its top TABLE_DROP below the table
/// plane, reaching from just in front of the patient to beyond the farthest target.
export function setTable(workspace) {
  table.clear();
  const z = (workspace ? workspace.table_z_m : -0.30) - TABLE_DROP;  // body z of the top
  const top = new THREE.Mesh(new THREE.BoxGeometry(1.3, 0.03, 0.75), tableTopMat);
  top.position.copy(toThree([-0.1, 0.52, z - 0.015]));
  table.add(top);
  const legH = SHOULDER_HEIGHT + z - 0.03;
  for (const [x, y] of [[-0.7, 0.2], [0.5, 0.2], [-0.7, 0.84], [0.5, 0.84]]) {
    const leg = new THREE.Mesh(new THREE.BoxGeometry(0.05, legH, 0.05), tableLegMat);
    leg.position.copy(toThree([x, y, z - 0.03 - legH / 2]));
    table.add(leg);
  }
  mergeChildren(table, baked);
}
setTable(null);

// A capsule from `a` to `b` (three coordinates).
function limb(a, b, radius, material) {
  const dir = new THREE.Vector3().subVectors(b, a);
  const len = dir.length();
  const m = (new THREE.Mesh(new THREE.CapsuleGeometry(radius, Math.max(len, 1e-3), 8, 16),
                                    material));
  m.position.copy(a).addScaledVector(dir, 0.5);
  m.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), dir.normalize());
  return m;
}

// The patient: right shoulder centre at the origin; the left side and the body do not move.
function buildMannequin() {
  const g = new THREE.Group();
  const B = (x, y, z) => toThree([x, y, z]);
  const chest = (new THREE.Mesh(new THREE.CapsuleGeometry(0.15, 0.34, 8, 24), mat.body));
  chest.scale.set(1.25, 1, 0.7);
  chest.position.copy(B(-0.19, 0, -0.2));
  g.add(chest);
  const hips = (new THREE.Mesh(new THREE.CapsuleGeometry(0.14, 0.08, 8, 24), mat.body));
  hips.scale.set(1.15, 1, 0.75);
  hips.position.copy(B(-0.19, 0, -0.55));
  g.add(hips);
  g.add(limb(B(-0.19, 0, 0.02), B(-0.19, 0, 0.12), 0.045, mat.body));  // neck
  const head = (new THREE.Mesh(new THREE.SphereGeometry(0.105, 32, 24), mat.body));
  head.scale.set(0.9, 1.1, 1);
  head.position.copy(B(-0.19, 0.01, 0.24));
  head.userData.head = true;
  g.add(head);
  // A face, so that front and back are obvious.
  const nose = (new THREE.Mesh(new THREE.ConeGeometry(0.02, 0.05, 16), mat.body));
  nose.position.copy(B(-0.19, 0.11, 0.235));
  nose.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), toThree([0, 1, 0]));
  nose.userData.head = true;
  g.add(nose);
  const eyeMat = new THREE.MeshBasicMaterial({ color: 0x1b2633 });
  for (const dx of [-0.035, 0.035]) {
    const eye = new THREE.Mesh(new THREE.SphereGeometry(0.012, 12, 8), eyeMat);
    eye.position.copy(B(-0.19 + dx, 0.1, 0.265));
    eye.userData.head = true;
    g.add(eye);
  }
  g.add(limb(B(-0.02, 0, 0.0), B(-0.36, 0, 0.0), 0.055, mat.body));  // shoulders
  g.add(limb(B(-0.38, 0, -0.02), B(-0.40, 0.0, -0.31), 0.045, mat.body));  // left upper arm
  g.add(limb(B(-0.40, 0.0, -0.31), B(-0.40, 0.03, -0.58), 0.038, mat.body));  // left forearm
  for (const x of [-0.1, -0.28]) {
    g.add(limb(B(x, 0, -0.62), B(x, 0.0, -1.0), 0.07, mat.body));
    g.add(limb(B(x, 0, -1.0), B(x, 0.0, -1.36), 0.055, mat.body));
    const foot = (new THREE.Mesh(new THREE.BoxGeometry(0.09, 0.05, 0.22), mat.body));
    foot.position.copy(B(x, 0.06, -1.395));
    g.add(foot);
  }
  const shoulder = (new THREE.Mesh(new THREE.SphereGeometry(0.058, 24, 16), mat.skin));
  g.add(shoulder);
  mergeChildren(g, baked, (o) => !o.userData.head);
  mergeChildren(g, baked, (o) => o.userData.head, { head: true });  // hidden in VR
  return g;
}
export const mannequin = buildMannequin();
world.add(mannequin);

// The tracked arm. Segment frames: z along the bone towards the proximal joint, so a bone
// extends along −z of its segment = −y of its three.js group.
export const arm = {
  upper: new THREE.Group(),
  fore: new THREE.Group(),
  finger: new THREE.Group(),  // the moving finger of the split hook, pivot at the wrist
  hookTip: new THREE.Object3D(),
  lengths: { upper: 0.30, fore: 0.33 },
  tableTop: false,  // one IMU on the forearm, the elbow on its pivot (docs/arm.md)
};
world.add(arm.upper);
world.add(arm.fore);
/// The table-top elbow pad (armrest) under the pivot; shown in table-top mode only.
export const elbowPad = new THREE.Mesh(new THREE.CylinderGeometry(0.07, 0.07, 0.02, 28), mat.pad);
elbowPad.visible = false;
world.add(elbowPad);
/// Puts the pad under the elbow pivot `p` (body frame, m) and shows it.
export function placeElbowPad(p) {
  const v = toThree(p);
  elbowPad.position.set(v.x, v.y - 0.046 - 0.01, v.z);
  elbowPad.visible = true;
}

function hookFinger(sign) {
  // A split-hook finger: straight from the wrist unit, then curling inward at the tip.
  const pts = [[0, 0], [0.006, -0.03], [0.013, -0.062], [0.012, -0.085], [0.002, -0.099],
               [-0.008, -0.1]].map(([x, y]) => new THREE.Vector3(sign * x, y, 0));
  const curve = new THREE.CatmullRomCurve3(pts);
  return (new THREE.Mesh(new THREE.TubeGeometry(curve, 32, 0.0075, 10, false), mat.metal));
}

export function buildArm() {
  for (const g of [arm.upper, arm.fore]) g.clear();
  arm.finger.clear();
  const Lu = arm.lengths.upper;
  const Lf = arm.lengths.fore;
  const Y = (y) => new THREE.Vector3(0, y, 0);
  if (arm.tableTop) {
    // One IMU: the upper arm is the resting posture (shoulder → pivot), faded, no sensor on it;
    // the elbow rests on a pad at the pivot.
    arm.upper.add(limb(Y(-0.02), Y(-Lu + 0.03), 0.047, mat.untracked));
  } else {
    arm.upper.add(limb(Y(-0.02), Y(-Lu + 0.03), 0.047, mat.skin));
    const strapU = (new THREE.Mesh(new THREE.CylinderGeometry(0.05, 0.05, 0.03, 24), mat.strap));
    strapU.position.y = -0.5 * Lu;
    arm.upper.add(strapU);
    const imuU = (new THREE.Mesh(new THREE.BoxGeometry(0.035, 0.045, 0.012), mat.sensor));
    imuU.position.set(0.05, -0.5 * Lu, 0);
    imuU.rotation.y = Math.PI / 2;
    arm.upper.add(imuU);
  }
  const elbow = (new THREE.Mesh(new THREE.SphereGeometry(0.046, 24, 16), mat.skin));
  arm.fore.add(elbow);
  // Residual limb, then the socket, the wrist unit and the hook (tip at Lf).
  const hookLen = 0.1;
  const wristEnd = Lf - hookLen;
  const wristLen = 0.035;
  const socketEnd = wristEnd - wristLen;
  arm.fore.add(limb(Y(0), Y(-0.1), 0.042, mat.skin));
  const socket = (new THREE.Mesh(
      new THREE.CylinderGeometry(0.049, 0.031, socketEnd - 0.06, 28), mat.socket));
  socket.position.y = -0.06 - 0.5 * (socketEnd - 0.06);
  arm.fore.add(socket);
  const rim = (new THREE.Mesh(new THREE.TorusGeometry(0.048, 0.005, 8, 28), mat.socket));
  rim.rotation.x = Math.PI / 2;
  rim.position.y = -0.06;
  arm.fore.add(rim);
  const imuF = (new THREE.Mesh(new THREE.BoxGeometry(0.035, 0.045, 0.012), mat.sensor));
  imuF.position.set(0.046, -0.45 * socketEnd, 0);
  imuF.rotation.y = Math.PI / 2;
  arm.fore.add(imuF);
  const wrist = (new THREE.Mesh(new THREE.CylinderGeometry(0.024, 0.027, wristLen, 24),
                                        mat.metal));
  wrist.position.y = -socketEnd - 0.5 * wristLen;
  arm.fore.add(wrist);
  const fixed = hookFinger(-1);
  fixed.position.y = -wristEnd;
  arm.fore.add(fixed);
  arm.finger.add(hookFinger(1));
  arm.finger.position.set(0.004, -wristEnd, 0);
  arm.fore.add(arm.finger);
  const cable = (new THREE.Mesh(new THREE.CylinderGeometry(0.003, 0.003, socketEnd, 6),
                                        mat.strap));
  cable.position.set(-0.05, -0.5 * socketEnd, -0.01);
  arm.fore.add(cable);
  arm.hookTip.position.y = -Lf;
  arm.fore.add(arm.hookTip);
  mergeChildren(arm.upper, baked);
  mergeChildren(arm.fore, baked, (o) => o.material !== mat.metal);
  mergeChildren(arm.fore, mat.metal, (o) => o.material === mat.metal);
}
buildArm();

/// Puts the arm in the pose of a stream message (type "pose", docs/streaming.md).
export function applyPose(m) {
  arm.upper.position.set(0, 0, 0);
  arm.upper.quaternion.copy(quatToThree(m.segments.upper_arm.q));
  arm.fore.position.copy(toThree(m.joints.elbow));
  arm.fore.quaternion.copy(quatToThree(m.segments.forearm.q));
  setHookOpening(m.hook_open_mm || 0);
  if (m.tracking === 'table_top') placeElbowPad(m.joints.elbow);
}

/// Where the scene graph draws the hook tip and the elbow (body frame, m): what the browser
/// tests compare with the tracker's output.
export function renderedJoints() {
  scene.updateMatrixWorld(true);
  const tip = new THREE.Vector3();
  arm.hookTip.getWorldPosition(tip);
  const elbow = new THREE.Vector3();
  arm.fore.getWorldPosition(elbow);
  return { hook: toBody(tip), elbow: toBody(elbow) };
}

/// The arm's segment lengths (m) and mode from a hello message or a replay summary; rebuilds it.
export function setArmShape(segments, imuCount) {
  arm.lengths = { upper: segments.upper_arm.length_m, fore: segments.forearm.length_m };
  arm.tableTop = imuCount === 1;
  buildArm();
}

export function setHookOpening(mm) {
  // The moving finger turns about its pivot; its tip (≈ 0.1 m out) travels `mm`.
  const angle = Math.atan2(Math.max(0, Math.min(mm, 120)) / 1000, 0.1);
  arm.finger.rotation.z = angle;
}

// Camera: simple orbit around a target (drag to turn, wheel to zoom).
const orbit = { target: new THREE.Vector3(-0.12, -0.3, 0.05), az: 0.5, el: 0.12, dist: 2.3 };
// [azimuth, elevation, distance, target]: the patient's view looks over the right shoulder at
// the table; front / side / top show the whole patient.
const views = {
  patient: [Math.PI - 0.6, 0.75, 1.5, toThree([-0.05, 0.42, -0.3])],
  front: [0.5, 0.12, 2.3], side: [Math.PI / 2 + 0.15, 0.1, 2.1], top: [0.3, 1.35, 2.3],
};
export function setView(name) {
  const [az, el, dist, target] = views[name];
  [orbit.az, orbit.el, orbit.dist] = [az, el, dist];
  orbit.target.copy(target || new THREE.Vector3(-0.12, -0.3, 0.05));
  placeCamera();
}
function placeCamera() {
  const { target, az, el, dist } = orbit;
  // az = 0 looks at the patient's front (the patient faces three −z).
  camera.position.set(target.x + dist * Math.cos(el) * Math.sin(az), target.y + dist * Math.sin(el),
                      target.z - dist * Math.cos(el) * Math.cos(az));
  camera.lookAt(target);
}
let drag = null;
renderer.domElement.addEventListener('pointerdown', (e) => { drag = { x: e.clientX, y: e.clientY }; });
window.addEventListener('pointerup', () => { drag = null; });
window.addEventListener('pointermove', (e) => {
  if (!drag) return;
  orbit.az -= (e.clientX - drag.x) * 0.008;
  orbit.el = Math.max(-0.3, Math.min(1.45, orbit.el + (e.clientY - drag.y) * 0.006));
  drag = { x: e.clientX, y: e.clientY };
  placeCamera();
});
renderer.domElement.addEventListener('wheel', (e) => {
  e.preventDefault();
  orbit.dist = Math.max(0.8, Math.min(6, orbit.dist * (1 + Math.sign(e.deltaY) * 0.08)));
  placeCamera();
}, { passive: false });
for (const b of document.querySelectorAll('#view-buttons button')) {
  b.addEventListener('click', () => setView(b.dataset.view));
}
setView('patient');

export function resize() {
  const w = container.clientWidth || 640;
  const h = container.clientHeight || 480;
  renderer.setSize(w, h, false);
  renderer.domElement.style.width = '100%';
  renderer.domElement.style.height = '100%';
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}
resize();

// Adaptive resolution: every second, the pixel ratio steps down when frames were slow (below
// 55 fps) and back up after three seconds at 59 fps or more (never in VR, where the headset's
// compositor decides). `stats` is what the browser test and the status read.
export const renderStats = { fps: 0, pixelRatio: FIXED_PIXEL_RATIO || MAX_PIXEL_RATIO, frames: 0 };
let statT0 = 0;
let statFrames = 0;
let goodSeconds = 0;
export function adaptResolution(now) {
  renderStats.frames++;
  statFrames++;
  if (!statT0) statT0 = now;
  if (now - statT0 < 1000) return;
  renderStats.fps = (1000 * statFrames) / (now - statT0);
  statT0 = now;
  statFrames = 0;
  if (renderer.xr.isPresenting || FIXED_PIXEL_RATIO) return;
  let pr = renderStats.pixelRatio;
  if (renderStats.fps < 55 && pr > 0.4) {
    pr = Math.max(0.4, pr * 0.8);
    goodSeconds = 0;
  } else if (renderStats.fps >= 59 && pr < MAX_PIXEL_RATIO && ++goodSeconds >= 3) {
    pr = Math.min(MAX_PIXEL_RATIO, pr * 1.15);
    goodSeconds = 0;
  }
  if (pr !== renderStats.pixelRatio) {
    renderStats.pixelRatio = pr;
    renderer.setPixelRatio(pr);
    resize();
  }
}
