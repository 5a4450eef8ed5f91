// Dropped or picked files → a MeshSource for GroomService.load, switching on the extension (three.js editor's
// Loader pattern, parsers imported lazily). OBJ and PLY go to the core as bytes (it keeps polygons as polygons,
// docs/method.md §1); glTF/GLB and STL are parsed by three.js and merged into one indexed triangle mesh (world
// transforms applied), which the core welds.
import type { MeshSource } from '../core/groomService';

/** Larger files are refused before reading: the core holds the bytes plus the parsed mesh in a 32-bit heap. */
export const MAX_FILE_BYTES = 512 * 1024 * 1024;

export const SUPPORTED_EXTENSIONS = ['obj', 'ply', 'glb', 'gltf', 'stl'] as const;

/** A file the app cannot use, with a message fit to show as is. */
export class LoadError extends Error {
  constructor(message: string, readonly code: 'empty-file' | 'too-large' | 'unsupported-format' | 'external-resources' | 'parse-error' | 'no-meshes') {
    super(message);
    this.name = 'LoadError';
  }
}

export function extensionOf(name: string): string {
  const base = name.split(/[\\/]/).pop() ?? name;
  const dot = base.lastIndexOf('.');
  return dot > 0 ? base.slice(dot + 1).toLowerCase() : '';
}

function formatBytes(n: number): string {
  if (n >= 1024 * 1024 * 1024) return `${(n / 1024 / 1024 / 1024).toFixed(1)} GB`;
  if (n >= 1024 * 1024) return `${(n / 1024 / 1024).toFixed(1)} MB`;
  return `${Math.max(1, Math.round(n / 1024))} KB`;
}

export function checkSize(name: string, size: number): void {
  if (size === 0) throw new LoadError(`"${name}" is empty (0 bytes).`, 'empty-file');
  if (size > MAX_FILE_BYTES) {
    throw new LoadError(`"${name}" is ${formatBytes(size)}; the limit is 512 MB. Split the groom into several files.`, 'too-large');
  }
}

function unsupported(name: string): LoadError {
  const ext = extensionOf(name);
  const what = ext ? `".${ext}" files are not supported` : 'a file without an extension is not supported';
  return new LoadError(`Cannot open "${name}": ${what}. Drop an .obj, .ply, .glb, .gltf or .stl mesh.`, 'unsupported-format');
}

/** Read a dropped/picked file into a MeshSource. Rejects with a LoadError whose message says what to do. */
export async function readDroppedFile(file: File): Promise<MeshSource> {
  checkSize(file.name, file.size);
  const ext = extensionOf(file.name);
  if (!(SUPPORTED_EXTENSIONS as readonly string[]).includes(ext)) throw unsupported(file.name);
  // An OBJ or PLY is not read here: the workers read it (a Blob crosses to a worker by reference), so a big file
  // costs the page's main thread nothing. Other formats are converted here.
  if (ext === 'obj' || ext === 'ply') return { kind: 'blob', name: file.name, format: ext, blob: file };
  return meshSourceFromBytes(file.name, new Uint8Array(await file.arrayBuffer()));
}

/** The same from a name and bytes (automation, samples). */
export async function meshSourceFromBytes(name: string, bytes: Uint8Array): Promise<MeshSource> {
  checkSize(name, bytes.byteLength);
  const ext = extensionOf(name);
  switch (ext) {
    case 'obj':
      return { kind: 'file', name, format: 'obj', bytes };
    case 'ply':
      return { kind: 'file', name, format: 'ply', bytes };
    case 'glb':
    case 'gltf':
      return gltfToIndexed(name, bytes);
    case 'stl':
      return stlToIndexed(name, bytes);
    default:
      throw unsupported(name);
  }
}

// --- glTF ---------------------------------------------------------------------------------------------------------

const GLB_MAGIC = 0x46546c67; // 'glTF'

/** The JSON chunk of a .glb, or the whole text of a .gltf. */
export function gltfJson(bytes: Uint8Array): { json: GltfJson; binary: boolean } {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const binary = bytes.byteLength >= 12 && view.getUint32(0, true) === GLB_MAGIC;
  let text: string;
  if (binary) {
    if (bytes.byteLength < 20) throw new LoadError('This .glb is truncated (no JSON chunk).', 'parse-error');
    const length = view.getUint32(12, true);
    if (20 + length > bytes.byteLength) throw new LoadError('This .glb is truncated (the JSON chunk runs past the end).', 'parse-error');
    text = new TextDecoder().decode(bytes.subarray(20, 20 + length));
  } else {
    text = new TextDecoder().decode(bytes);
  }
  try {
    return { json: JSON.parse(text) as GltfJson, binary };
  } catch {
    throw new LoadError(binary ? 'This .glb has a malformed JSON chunk.' : 'This .gltf is not valid JSON (a .glb renamed to .gltf?).', 'parse-error');
  }
}

interface GltfJson {
  buffers?: Array<{ uri?: string; byteLength?: number }>;
  images?: Array<{ uri?: string; bufferView?: number }>;
  textures?: unknown[];
  materials?: unknown[];
  meshes?: unknown[];
}

/** External files (buffers or images) a glTF needs besides itself. */
export function externalUris(json: GltfJson): { buffers: string[]; images: string[] } {
  const isExternal = (uri: string | undefined): uri is string => typeof uri === 'string' && !uri.startsWith('data:');
  return {
    buffers: (json.buffers ?? []).map((b) => b.uri).filter(isExternal),
    images: (json.images ?? []).map((i) => i.uri).filter(isExternal),
  };
}

async function gltfToIndexed(name: string, bytes: Uint8Array): Promise<MeshSource> {
  const { json, binary } = gltfJson(bytes);
  const external = externalUris(json);
  if (external.buffers.length > 0) {
    throw new LoadError(
      `"${name}" keeps its geometry in separate file(s) (${external.buffers.join(', ')}), which can't be read from one ` +
        'dropped file. Export it as a single .glb (or a .gltf with embedded buffers) and drop that.',
      'external-resources',
    );
  }
  // Only geometry matters: drop images and textures so the loader never fetches or decodes them.
  let input: ArrayBuffer | string;
  if (!binary || external.images.length > 0 || (json.images?.length ?? 0) > 0) {
    const stripped = stripTextures(json);
    if (binary) {
      input = rebuildGlb(bytes, stripped);
    } else {
      input = JSON.stringify(stripped);
    }
  } else {
    input = bytes.slice().buffer;
  }
  const { GLTFLoader } = await import('three/examples/jsm/loaders/GLTFLoader.js');
  const loader = new GLTFLoader();
  const gltf = await new Promise<{ scene: import('three').Object3D }>((resolve, reject) => {
    try {
      loader.parse(input, '', resolve, (error: unknown) => reject(error));
    } catch (error) {
      reject(error);
    }
  }).catch((error: unknown) => {
    throw new LoadError(`Could not read "${name}": ${error instanceof Error ? error.message : String(error)}`, 'parse-error');
  });
  return { name, ...(await mergeMeshes(gltf.scene, name)) };
}

function stripTextures(json: GltfJson): GltfJson {
  const copy = JSON.parse(JSON.stringify(json)) as GltfJson & { samplers?: unknown[]; materials?: Array<Record<string, unknown>> };
  delete copy.images;
  delete copy.textures;
  delete copy.samplers;
  for (const material of copy.materials ?? []) {
    const pbr = material.pbrMetallicRoughness as Record<string, unknown> | undefined;
    if (pbr) { delete pbr.baseColorTexture; delete pbr.metallicRoughnessTexture; }
    delete material.normalTexture;
    delete material.occlusionTexture;
    delete material.emissiveTexture;
    delete material.extensions;
  }
  const used = (copy as { extensionsUsed?: string[] }).extensionsUsed;
  if (used) (copy as { extensionsUsed?: string[] }).extensionsUsed = used.filter((e) => !/texture/i.test(e));
  const required = (copy as { extensionsRequired?: string[] }).extensionsRequired;
  if (required) (copy as { extensionsRequired?: string[] }).extensionsRequired = required.filter((e) => !/texture/i.test(e));
  return copy;
}

/** A .glb with its JSON chunk replaced (the BIN chunk kept as is). */
function rebuildGlb(bytes: Uint8Array, json: GltfJson): ArrayBuffer {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const jsonLength = view.getUint32(12, true);
  const rest = bytes.subarray(20 + jsonLength);
  let text = JSON.stringify(json);
  while (new TextEncoder().encode(text).length % 4 !== 0) text += ' ';
  const jsonBytes = new TextEncoder().encode(text);
  const out = new Uint8Array(12 + 8 + jsonBytes.length + rest.length);
  const o = new DataView(out.buffer);
  o.setUint32(0, GLB_MAGIC, true);
  o.setUint32(4, 2, true);
  o.setUint32(8, out.length, true);
  o.setUint32(12, jsonBytes.length, true);
  o.setUint32(16, 0x4e4f534a, true); // 'JSON'
  out.set(jsonBytes, 20);
  out.set(rest, 20 + jsonBytes.length);
  return out.buffer;
}

// --- STL ----------------------------------------------------------------------------------------------------------

async function stlToIndexed(name: string, bytes: Uint8Array): Promise<MeshSource> {
  const THREE = await import('three');
  const { STLLoader } = await import('three/examples/jsm/loaders/STLLoader.js');
  let geometry: import('three').BufferGeometry;
  try {
    geometry = new STLLoader().parse(bytes.slice().buffer);
  } catch (error) {
    throw new LoadError(`Could not read "${name}": ${error instanceof Error ? error.message : String(error)}`, 'parse-error');
  }
  const mesh = new THREE.Mesh(geometry);
  return { name, ...(await mergeMeshes(mesh, name)) };
}

// --- merging ------------------------------------------------------------------------------------------------------

/**
 * All triangle meshes under `root`, world transforms applied, into one indexed mesh. UVs and colours are kept when
 * any mesh has them (missing ones filled with 0 UVs / white).
 */
export async function mergeMeshes(root: import('three').Object3D, name = 'mesh'): Promise<{
  kind: 'indexed'; positions: Float32Array; indices: Uint32Array; uvs?: Float32Array; colors?: Float32Array;
}> {
  const THREE = await import('three');
  root.updateMatrixWorld(true);
  const meshes: import('three').Mesh[] = [];
  root.traverse((object) => {
    const mesh = object as import('three').Mesh;
    if (mesh.isMesh && mesh.geometry?.getAttribute('position')) meshes.push(mesh);
  });
  if (meshes.length === 0) throw new LoadError(`"${name}" contains no triangle meshes.`, 'no-meshes');

  let vertexCount = 0, indexCount = 0, anyUv = false, anyColor = false;
  for (const mesh of meshes) {
    const g = mesh.geometry;
    const n = g.getAttribute('position').count;
    vertexCount += n;
    indexCount += g.index ? g.index.count : n - (n % 3);
    anyUv ||= !!g.getAttribute('uv');
    anyColor ||= !!g.getAttribute('color');
  }
  const positions = new Float32Array(vertexCount * 3);
  const indices = new Uint32Array(indexCount);
  const uvs = anyUv ? new Float32Array(vertexCount * 2) : undefined;
  const colors = anyColor ? new Float32Array(vertexCount * 3).fill(1) : undefined;
  const v = new THREE.Vector3();
  let vBase = 0, iBase = 0;
  for (const mesh of meshes) {
    const g = mesh.geometry;
    const position = g.getAttribute('position');
    const uv = g.getAttribute('uv');
    const color = g.getAttribute('color');
    for (let i = 0; i < position.count; i++) {
      v.fromBufferAttribute(position, i).applyMatrix4(mesh.matrixWorld);
      positions.set([v.x, v.y, v.z], (vBase + i) * 3);
      if (uvs && uv) { uvs[(vBase + i) * 2] = uv.getX(i); uvs[(vBase + i) * 2 + 1] = uv.getY(i); }
      if (colors && color) {
        colors[(vBase + i) * 3] = color.getX(i);
        colors[(vBase + i) * 3 + 1] = color.getY(i);
        colors[(vBase + i) * 3 + 2] = color.getZ(i);
      }
    }
    if (g.index) {
      for (let i = 0; i < g.index.count; i++) indices[iBase + i] = vBase + g.index.getX(i);
      iBase += g.index.count;
    } else {
      const n = position.count - (position.count % 3);
      for (let i = 0; i < n; i++) indices[iBase + i] = vBase + i;
      iBase += n;
    }
    vBase += position.count;
  }
  const out: { kind: 'indexed'; positions: Float32Array; indices: Uint32Array; uvs?: Float32Array; colors?: Float32Array } =
    { kind: 'indexed', positions, indices };
  if (uvs) out.uvs = uvs;
  if (colors) out.colors = colors;
  return out;
}
