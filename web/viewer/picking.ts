// Click a tube to select it: raycast the (possibly hidden) tube mesh, map the hit triangle's first vertex to its
// tube through vertexTube. A press that moved more than a few pixels is an orbit drag, not a click.
import * as THREE from 'three';

export interface PickTarget {
  mesh: THREE.Mesh | null;
  vertexTube: Uint32Array | null;
}

/** The tube under normalized device coordinates (x, y in [-1, 1]), or -1. */
export function pickTube(camera: THREE.Camera, ndc: THREE.Vector2, target: PickTarget, raycaster = new THREE.Raycaster()): number {
  const { mesh, vertexTube } = target;
  if (!mesh || !vertexTube) return -1;
  raycaster.setFromCamera(ndc, camera);
  const hits = raycaster.intersectObject(mesh, false);
  for (const hit of hits) {
    const face = hit.face;
    if (!face) continue;
    const tube = vertexTube[face.a];
    if (tube !== undefined) return tube;
  }
  return -1;
}

/** Wire click-to-pick on a canvas; `onPick(tube)` gets -1 for a click on empty space. */
export function attachPicking(
  canvas: HTMLCanvasElement,
  camera: THREE.Camera,
  target: () => PickTarget,
  onPick: (tube: number) => void,
): () => void {
  const raycaster = new THREE.Raycaster();
  let down: { x: number; y: number; id: number } | null = null;
  const onDown = (e: PointerEvent): void => {
    if (e.button === 0) down = { x: e.clientX, y: e.clientY, id: e.pointerId };
  };
  const onUp = (e: PointerEvent): void => {
    if (!down || e.pointerId !== down.id) return;
    const moved = Math.hypot(e.clientX - down.x, e.clientY - down.y);
    down = null;
    if (moved > 4) return;
    const rect = canvas.getBoundingClientRect();
    const ndc = new THREE.Vector2(((e.clientX - rect.left) / rect.width) * 2 - 1, -((e.clientY - rect.top) / rect.height) * 2 + 1);
    onPick(pickTube(camera, ndc, target(), raycaster));
  };
  canvas.addEventListener('pointerdown', onDown);
  canvas.addEventListener('pointerup', onUp);
  return () => {
    canvas.removeEventListener('pointerdown', onDown);
    canvas.removeEventListener('pointerup', onUp);
  };
}
