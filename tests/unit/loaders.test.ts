// web/io/loaders.ts: OBJ/PLY pass through as bytes, glTF/GLB and STL become one indexed mesh with world transforms
// applied, and bad input gets a specific message.
import { beforeAll, describe, expect, it } from 'vitest';
import * as THREE from 'three';
import { GLTFExporter } from 'three/examples/jsm/exporters/GLTFExporter.js';
import { checkSize, extensionOf, LoadError, MAX_FILE_BYTES, meshSourceFromBytes, readDroppedFile } from '../../web/io/loaders';

// GLTFExporter builds its output through FileReader, which Node lacks: a minimal one over Blob.arrayBuffer().
beforeAll(() => {
  // GLTFLoader reads a .gltf's data: URIs through FileLoader (fetch), which dispatches ProgressEvents.
  if (typeof (globalThis as { ProgressEvent?: unknown }).ProgressEvent === 'undefined') {
    (globalThis as { ProgressEvent?: unknown }).ProgressEvent = class extends Event {
      lengthComputable: boolean; loaded: number; total: number;
      constructor(type: string, init: { lengthComputable?: boolean; loaded?: number; total?: number } = {}) {
        super(type);
        this.lengthComputable = !!init.lengthComputable; this.loaded = init.loaded ?? 0; this.total = init.total ?? 0;
      }
    };
  }
  if (typeof (globalThis as { FileReader?: unknown }).FileReader === 'undefined') {
    class NodeFileReader {
      result: ArrayBuffer | string | null = null;
      onload: ((e: unknown) => void) | null = null;
      onloadend: ((e: unknown) => void) | null = null;
      onerror: ((e: unknown) => void) | null = null;
      readAsArrayBuffer(blob: Blob): void {
        void blob.arrayBuffer().then((b) => { this.result = b; this.onload?.({ target: this }); this.onloadend?.({ target: this }); });
      }
      readAsDataURL(blob: Blob): void {
        void blob.arrayBuffer().then((b) => {
          this.result = `data:${blob.type || 'application/octet-stream'};base64,${Buffer.from(b).toString('base64')}`;
          this.onload?.({ target: this }); this.onloadend?.({ target: this });
        });
      }
    }
    (globalThis as { FileReader?: unknown }).FileReader = NodeFileReader;
  }
});

const enc = new TextEncoder();

function fileOf(name: string, bytes: Uint8Array | string): File {
  const data = typeof bytes === 'string' ? enc.encode(bytes) : bytes;
  return new File([data as Uint8Array<ArrayBuffer>], name);
}

/** Two meshes: a unit box (24 vertices, 12 triangles) translated by (10, 0, 0), and a plane (4 v, 2 t) scaled ×2. */
function testScene(): THREE.Scene {
  const scene = new THREE.Scene();
  const box = new THREE.Mesh(new THREE.BoxGeometry(1, 1, 1), new THREE.MeshStandardMaterial());
  box.position.set(10, 0, 0);
  const group = new THREE.Group();
  group.scale.setScalar(2);
  const plane = new THREE.Mesh(new THREE.PlaneGeometry(1, 1), new THREE.MeshStandardMaterial());
  group.add(plane);
  scene.add(box, group);
  return scene;
}

async function exportGlb(scene: THREE.Object3D, binary: boolean): Promise<Uint8Array> {
  const out = await new GLTFExporter().parseAsync(scene, { binary });
  return out instanceof ArrayBuffer ? new Uint8Array(out) : enc.encode(JSON.stringify(out));
}

describe('loaders: OBJ and PLY pass through', () => {
  it('hands a dropped OBJ to the workers as the file itself, unread (the page never copies its bytes)', async () => {
    const text = 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n';
    const file = fileOf('lock.OBJ', text);
    const source = await readDroppedFile(file);
    expect(source).toMatchObject({ kind: 'blob', format: 'obj', name: 'lock.OBJ' });
    if (source.kind !== 'blob') return;
    expect(source.blob).toBe(file);
    expect(await source.blob.text()).toBe(text);
    expect(await readDroppedFile(fileOf('a.ply', 'ply\n'))).toMatchObject({ kind: 'blob', format: 'ply' });
  });

  it('hands OBJ bytes (automation, samples, links) to the core unchanged', async () => {
    const bytes = enc.encode('v 0 0 0\n');
    const source = await meshSourceFromBytes('lock.obj', bytes);
    expect(source).toMatchObject({ kind: 'file', format: 'obj' });
    if (source.kind === 'file') expect(source.bytes).toBe(bytes);
  });

  it('hands PLY bytes to the core with format ply', async () => {
    const bytes = enc.encode('ply\nformat ascii 1.0\nelement vertex 0\nend_header\n');
    const source = await meshSourceFromBytes('a.ply', bytes);
    expect(source).toMatchObject({ kind: 'file', format: 'ply' });
    if (source.kind === 'file') expect(source.bytes).toBe(bytes);
  });
});

describe('loaders: errors', () => {
  it('rejects an unknown extension with a specific message', async () => {
    const error = await readDroppedFile(fileOf('groom.fbx', 'x')).catch((e: unknown) => e);
    expect(error).toBeInstanceOf(LoadError);
    expect((error as LoadError).code).toBe('unsupported-format');
    expect((error as Error).message).toContain('".fbx" files are not supported');
    expect((error as Error).message).toContain('.obj');
    const none = await meshSourceFromBytes('README', enc.encode('x')).catch((e: unknown) => e);
    expect((none as Error).message).toContain('without an extension');
  });

  it('rejects empty and oversized files', async () => {
    const empty = await readDroppedFile(fileOf('empty.obj', '')).catch((e: unknown) => e);
    expect((empty as LoadError).code).toBe('empty-file');
    expect((empty as Error).message).toContain('empty');
    expect(() => checkSize('huge.obj', MAX_FILE_BYTES + 1)).toThrow(/512 MB/);
    expect(() => checkSize('ok.obj', MAX_FILE_BYTES)).not.toThrow();
  });

  it('explains a .gltf with external buffers', async () => {
    const gltf = JSON.stringify({ asset: { version: '2.0' }, buffers: [{ uri: 'hair.bin', byteLength: 100 }] });
    const error = await meshSourceFromBytes('hair.gltf', enc.encode(gltf)).catch((e: unknown) => e);
    expect((error as LoadError).code).toBe('external-resources');
    expect((error as Error).message).toContain('hair.bin');
    expect((error as Error).message).toContain('.glb');
  });

  it('reports malformed glTF JSON', async () => {
    const error = await meshSourceFromBytes('x.gltf', enc.encode('{not json')).catch((e: unknown) => e);
    expect((error as LoadError).code).toBe('parse-error');
  });

  it('extension helper', () => {
    expect(extensionOf('a/b/c.GLB')).toBe('glb');
    expect(extensionOf('.hidden')).toBe('');
    expect(extensionOf('x.tar.gz')).toBe('gz');
  });
});

describe('loaders: glTF via three.js', () => {
  for (const binary of [true, false]) {
    it(`merges every mesh of a ${binary ? '.glb' : '.gltf (embedded)'} into one indexed mesh, transforms applied`, async () => {
      const bytes = await exportGlb(testScene(), binary);
      const source = await meshSourceFromBytes(binary ? 'scene.glb' : 'scene.gltf', bytes);
      expect(source.kind).toBe('indexed');
      if (source.kind !== 'indexed') return;
      expect(source.positions.length).toBe((24 + 4) * 3);
      expect(source.indices.length).toBe((12 + 2) * 3);
      expect(Math.max(...source.indices)).toBe(27);
      expect(source.uvs?.length).toBe(28 * 2);
      // the box moved to x = 10, the plane scaled ×2
      const xs: number[] = [], planeXs: number[] = [];
      for (let v = 0; v < 28; v++) (v < 24 ? xs : planeXs).push(source.positions[3 * v]);
      const boxFirst = Math.min(...xs) > 5;
      const box = boxFirst ? xs : planeXs;
      const plane = boxFirst ? planeXs : xs;
      if (boxFirst) {
        expect(Math.min(...box)).toBeCloseTo(9.5, 5);
        expect(Math.max(...box)).toBeCloseTo(10.5, 5);
      }
      const all = [...xs, ...planeXs];
      expect(Math.max(...all)).toBeCloseTo(10.5, 5);
      expect(Math.min(...all)).toBeCloseTo(-1, 5);
      expect(plane.length + box.length).toBe(28);
    });
  }

  it('reports a glTF with no meshes', async () => {
    const bytes = await exportGlb(new THREE.Group().add(new THREE.Object3D()), true);
    const error = await meshSourceFromBytes('empty.glb', bytes).catch((e: unknown) => e);
    expect((error as LoadError).code).toBe('no-meshes');
  });
});

describe('loaders: STL', () => {
  it('reads ASCII STL as indexed triangle soup', async () => {
    const stl = 'solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n';
    const source = await meshSourceFromBytes('t.stl', enc.encode(stl));
    expect(source.kind).toBe('indexed');
    if (source.kind === 'indexed') {
      expect(source.positions.length).toBe(9);
      expect([...source.indices]).toEqual([0, 1, 2]);
    }
  });
});
