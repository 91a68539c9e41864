// armtrack viewer, immersive VR (WebXR through three.js): an "Enter VR" button shown only when
// navigator.xr offers 'immersive-vr'; in the headset the body is anchored to the head pose — the
// right shoulder placed below and beside the eyes, the patient facing where the headset looked —
// at the start of the VR session and again whenever the tracker (re)starts tracking or a
// controller's squeeze button is pressed. The desktop view stays the default.
import * as THREE from '/vendor/three/build/three.module.js';
import { mannequin, renderer, world } from './scene.js';

/// From the eyes to the right shoulder centre in the body frame (x right, y forward, z up), m:
/// the mannequin's proportions (scene.js).
const EYES_TO_SHOULDER = [0.19, -0.09, -0.26];

export const xr = { supported: false, presenting: false, anchors: 0, error: '' };
let anchorPending = false;

/// Shows `button` when the browser can enter immersive VR.
export function setupXR(button) {
  button.hidden = true;
  const system = navigator.xr;
  if (!system || typeof system.isSessionSupported !== 'function') return;
  system.isSessionSupported('immersive-vr').then((ok) => {
    xr.supported = !!ok;
    button.hidden = !ok;
  }).catch(() => { button.hidden = true; });
  button.addEventListener('click', async () => {
    if (renderer.xr.isPresenting) { renderer.xr.getSession().end(); return; }
    try {
      const session = await system.requestSession('immersive-vr', { optionalFeatures: ['local-floor'] });
      renderer.xr.setReferenceSpaceType('local-floor');
      await renderer.xr.setSession(session);
      xr.presenting = true;
      button.textContent = 'Exit VR';
      showHead(false);
      anchorPending = true;
      session.addEventListener('squeeze', () => { anchorPending = true; });
      session.addEventListener('end', () => {
        xr.presenting = false;
        button.textContent = 'Enter VR';
        world.position.set(0, 0, 0);
        world.quaternion.identity();
        showHead(true);
      });
    } catch (e) {
      xr.error = String(e && e.message || e);
      button.textContent = 'VR could not start';
      setTimeout(() => { button.textContent = 'Enter VR'; }, 3000);
    }
  });
}

/// Asks for the body to be placed at the head again on the next VR frame.
export function reanchor() { anchorPending = true; }

function showHead(visible) {
  mannequin.traverse((o) => { if (o.userData.head) o.visible = visible; });
}

const head = new THREE.Vector3();
const headQ = new THREE.Quaternion();
const forward = new THREE.Vector3();
const yaw = new THREE.Quaternion();
const up = new THREE.Vector3(0, 1, 0);

/// Call each frame before rendering: anchors the body when asked, in VR only.
export function updateXR() {
  if (!renderer.xr.isPresenting || !anchorPending) return;
  const cam = renderer.xr.getCamera();
  cam.matrixWorld.decompose(head, headQ, forward);
  if (!(head.lengthSq() > 0)) return;  // no pose yet
  forward.set(0, 0, -1).applyQuaternion(headQ).setY(0);
  if (forward.lengthSq() < 1e-6) return;
  // The body faces three's −z: turn it about the vertical to the head's heading.
  yaw.setFromAxisAngle(up, Math.atan2(-forward.x, -forward.z));
  const [x, y, z] = EYES_TO_SHOULDER;
  const offset = new THREE.Vector3(x, z, -y).applyQuaternion(yaw);
  world.quaternion.copy(yaw);
  world.position.copy(head).add(offset);
  anchorPending = false;
  xr.anchors++;
}
