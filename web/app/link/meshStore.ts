// Local mesh files, kept in IndexedDB by SHA-256 so a link or an autosave of a dropped mesh ({kind: 'file',
// name, bytes, sha256}) reopens on this machine without dropping the file again. Least recently used files
// are evicted past a total size cap. Without IndexedDB (Node, Vitest, some private modes) an in-memory backend
// does the same for the session. Metadata and bytes live in two object stores, so eviction reads no mesh data.

export interface MeshMeta {
  name: string;
  bytes: number;
  /** 64 lowercase hex digits. */
  sha256: string;
}

export interface StoredMesh extends MeshMeta {
  data: ArrayBuffer;
  /** ms since the epoch, when first saved. */
  savedAt: number;
}

interface MetaRecord extends MeshMeta {
  savedAt: number;
  /** ms since the epoch, last save or load (the LRU order). */
  usedAt: number;
}

export const DEFAULT_CAP_BYTES = 512 * 1024 * 1024;

// --- hashing and matching ---------------------------------------------------------------------------------------

type Subtle = Pick<SubtleCrypto, 'digest'>;

function toHex(buffer: ArrayBuffer): string {
  let hex = '';
  for (const b of new Uint8Array(buffer)) hex += b.toString(16).padStart(2, '0');
  return hex;
}

/** SHA-256 of the bytes, 64 lowercase hex digits. crypto.subtle needs a secure context (https or localhost). */
export async function hashBytes(data: ArrayBuffer | Uint8Array, subtle: Subtle | undefined = globalThis.crypto?.subtle): Promise<string> {
  if (!subtle) throw new Error('cannot fingerprint the mesh: this page has no crypto.subtle (open it over https or from localhost)');
  // digest wants a BufferSource backed by an ArrayBuffer; a view of a SharedArrayBuffer is copied.
  const bytes = data instanceof Uint8Array ? (data.buffer instanceof ArrayBuffer ? data : new Uint8Array(data)) : new Uint8Array(data);
  return toHex(await subtle.digest('SHA-256', bytes as Uint8Array<ArrayBuffer>));
}

/**
 * SHA-256 of a Blob (a dropped File), like hashBytes. In a page it is read and digested in a short-lived worker
 * (hashWorker.ts): the main thread never touches the bytes. Elsewhere (Node, or a `subtle` given) on this thread.
 */
export async function hashBlob(blob: Blob, subtle?: Subtle): Promise<string> {
  if (subtle || typeof Worker === 'undefined' || typeof window === 'undefined') return hashBytes(await blob.arrayBuffer(), subtle);
  const worker = new Worker(new URL('./hashWorker.ts', import.meta.url), { type: 'module' });
  try {
    const reply = await new Promise<{ hex?: string; error?: string }>((resolve, reject) => {
      worker.onmessage = (event: MessageEvent<{ hex?: string; error?: string }>) => resolve(event.data);
      worker.onerror = (event) => reject(new Error(event.message || 'the hashing worker failed'));
      worker.postMessage(blob);
    });
    if (reply.hex === undefined) throw new Error(`cannot fingerprint the mesh: ${reply.error ?? 'no answer'}`);
    return reply.hex;
  } finally {
    worker.terminate();
  }
}

const count = (n: number): string => n.toLocaleString('en-US');
const describe = (m: MeshMeta): string => `${m.name} (${count(m.bytes)} bytes${m.sha256 ? `, sha256 ${m.sha256.slice(0, 8)}…` : ''})`;

export type MeshMatch =
  | { ok: true; renamed: boolean; message?: string }
  | { ok: false; message: string };

/**
 * Whether a dropped file is the mesh a link expects. The bytes decide (size and hash); another name for the
 * same bytes matches, with a note.
 */
export function checkMeshMatch(actual: MeshMeta, expected: MeshMeta): MeshMatch {
  if (actual.bytes === expected.bytes && actual.sha256.toLowerCase() === expected.sha256.toLowerCase()) {
    return actual.name === expected.name
      ? { ok: true, renamed: false }
      : { ok: true, renamed: true, message: `${actual.name} has the same contents as the link's ${expected.name}` };
  }
  return { ok: false, message: `expected ${describe(expected)}, got ${describe(actual)}` };
}

/** Hash a dropped file and compare it with what the link expects (skips the hash when the size already differs). */
export async function checkDroppedFile(
  file: { name: string; arrayBuffer(): Promise<ArrayBuffer> },
  expected: MeshMeta,
  subtle?: Subtle,
): Promise<MeshMatch & { meta: MeshMeta; data: ArrayBuffer }> {
  const data = await file.arrayBuffer();
  // '' = not computed: the size already says it is another file.
  const sha256 = data.byteLength === expected.bytes ? await hashBytes(data, subtle) : '';
  const meta = { name: file.name, bytes: data.byteLength, sha256 };
  return { ...checkMeshMatch(meta, expected), meta, data };
}

// --- backends ---------------------------------------------------------------------------------------------------

/** The storage under the LRU logic: plain records, no policy. */
export interface MeshBackend {
  allMeta(): Promise<MetaRecord[]>;
  getMeta(sha256: string): Promise<MetaRecord | null>;
  getData(sha256: string): Promise<ArrayBuffer | null>;
  /** A Blob is kept as one (IndexedDB stores it by reference, off the main thread); bytes as given. */
  put(meta: MetaRecord, data: ArrayBuffer | Blob): Promise<void>;
  putMeta(meta: MetaRecord): Promise<void>;
  delete(sha256: string): Promise<void>;
}

export function memoryBackend(): MeshBackend {
  const metas = new Map<string, MetaRecord>();
  const datas = new Map<string, ArrayBuffer | Blob>();
  return {
    allMeta: async () => [...metas.values()].map((m) => ({ ...m })),
    getMeta: async (sha) => { const m = metas.get(sha); return m ? { ...m } : null; },
    getData: async (sha) => {  // a copy, like IndexedDB: the caller may transfer it
      const data = datas.get(sha);
      return data === undefined ? null : data instanceof ArrayBuffer ? data.slice(0) : data.arrayBuffer();
    },
    put: async (meta, data) => { metas.set(meta.sha256, { ...meta }); datas.set(meta.sha256, data); },
    putMeta: async (meta) => { if (metas.has(meta.sha256)) metas.set(meta.sha256, { ...meta }); },
    delete: async (sha) => { metas.delete(sha); datas.delete(sha); },
  };
}

const DB_VERSION = 1;
const META = 'meta';
const DATA = 'data';

function request<T>(req: IDBRequest<T>): Promise<T> {
  return new Promise((resolve, reject) => {
    req.onsuccess = () => resolve(req.result);
    req.onerror = () => reject(req.error ?? new Error('IndexedDB request failed'));
  });
}

function done(tx: IDBTransaction): Promise<void> {
  return new Promise((resolve, reject) => {
    tx.oncomplete = () => resolve();
    tx.onerror = () => reject(tx.error ?? new Error('IndexedDB transaction failed'));
    tx.onabort = () => reject(tx.error ?? new Error('IndexedDB transaction aborted (quota?)'));
  });
}

export function indexedDbBackend(factory: IDBFactory, dbName = 'hairtubes-meshes'): MeshBackend {
  let opened: Promise<IDBDatabase> | null = null;
  const db = (): Promise<IDBDatabase> => {
    if (opened) return opened;
    opened = new Promise<IDBDatabase>((resolve, reject) => {
      const req = factory.open(dbName, DB_VERSION);
      req.onupgradeneeded = () => {
        const d = req.result;
        if (!d.objectStoreNames.contains(META)) d.createObjectStore(META, { keyPath: 'sha256' });
        if (!d.objectStoreNames.contains(DATA)) d.createObjectStore(DATA);
      };
      req.onsuccess = () => resolve(req.result);
      req.onerror = () => reject(req.error ?? new Error('IndexedDB could not be opened'));
      req.onblocked = () => reject(new Error('IndexedDB is blocked by another tab of hairtubes'));
    });
    opened.catch(() => { opened = null; });  // a later call may try again (e.g. once the other tab closed)
    return opened;
  };
  return {
    async allMeta() {
      const tx = (await db()).transaction(META, 'readonly');
      return (await request(tx.objectStore(META).getAll())) as MetaRecord[];
    },
    async getMeta(sha) {
      const tx = (await db()).transaction(META, 'readonly');
      return ((await request(tx.objectStore(META).get(sha))) as MetaRecord | undefined) ?? null;
    },
    async getData(sha) {
      const tx = (await db()).transaction(DATA, 'readonly');
      const value = (await request(tx.objectStore(DATA).get(sha))) as unknown;
      if (value instanceof Blob) return value.arrayBuffer();
      return value instanceof ArrayBuffer ? value : null;
    },
    async put(meta, data) {
      const tx = (await db()).transaction([META, DATA], 'readwrite');
      tx.objectStore(DATA).put(data, meta.sha256);
      tx.objectStore(META).put(meta);
      await done(tx);
    },
    async putMeta(meta) {
      const tx = (await db()).transaction(META, 'readwrite');
      tx.objectStore(META).put(meta);
      await done(tx);
    },
    async delete(sha) {
      const tx = (await db()).transaction([META, DATA], 'readwrite');
      tx.objectStore(META).delete(sha);
      tx.objectStore(DATA).delete(sha);
      await done(tx);
    },
  };
}

/**
 * IndexedDB that can fail at run time (private modes, a full disk, a blocked upgrade): on the first error the
 * store goes on in memory for the session rather than failing every save.
 */
function withMemoryFallback(primary: MeshBackend, onFallback: () => void): MeshBackend {
  const memory = memoryBackend();
  let active = primary;
  const guard = <A extends unknown[], R>(pick: (b: MeshBackend) => (...args: A) => Promise<R>) => async (...args: A): Promise<R> => {
    if (active === primary) {
      try {
        return await pick(primary)(...args);
      } catch {
        active = memory;
        onFallback();
      }
    }
    return pick(memory)(...args);
  };
  return {
    allMeta: guard((b) => b.allMeta),
    getMeta: guard((b) => b.getMeta),
    getData: guard((b) => b.getData),
    put: guard((b) => b.put),
    putMeta: guard((b) => b.putMeta),
    delete: guard((b) => b.delete),
  };
}

// --- the store --------------------------------------------------------------------------------------------------

export interface MeshStoreOptions {
  /** The IndexedDB factory; null (or absent with no global indexedDB) → in memory. */
  indexedDB?: IDBFactory | null;
  /** Or a backend outright (tests). */
  backend?: MeshBackend;
  capBytes?: number;
  now?: () => number;
  subtle?: Subtle;
}

export interface SaveResult extends MeshMeta {
  /** false when the file alone is over the cap (not kept; the groom works, a reload will ask for the file). */
  stored: boolean;
  /** sha256 of files evicted to make room. */
  evicted: string[];
}

export interface MeshStore {
  /** 'indexeddb' or 'memory' (the latter forgets on reload; also after IndexedDB failed at run time). */
  readonly kind: 'indexeddb' | 'memory';
  /**
   * Keep a mesh's bytes under their SHA-256 (given, when the caller has it already). A Blob (a dropped File) is
   * stored as it is: no copy, no hash, no serialization on the main thread.
   */
  saveMesh(name: string, data: ArrayBuffer | Uint8Array | Blob, sha256?: string): Promise<SaveResult>;
  loadMesh(sha256: string): Promise<StoredMesh | null>;
  listMeshes(): Promise<Array<MeshMeta & { savedAt: number; usedAt: number }>>;
  deleteMesh(sha256: string): Promise<void>;
  totalBytes(): Promise<number>;
}

function ownBuffer(data: ArrayBuffer | Uint8Array): ArrayBuffer {
  // A copy: the caller may reuse or transfer its buffer, and a view may cover only part of one.
  const view = data instanceof Uint8Array ? data : new Uint8Array(data);
  const copy = new ArrayBuffer(view.byteLength);
  new Uint8Array(copy).set(view);
  return copy;
}

export function createMeshStore(options: MeshStoreOptions = {}): MeshStore {
  const factory = options.indexedDB === undefined ? (globalThis.indexedDB ?? null) : options.indexedDB;
  let kind: MeshStore['kind'] = !options.backend && factory ? 'indexeddb' : 'memory';
  const backend = options.backend
    ?? (factory ? withMemoryFallback(indexedDbBackend(factory), () => { kind = 'memory'; }) : memoryBackend());
  const cap = options.capBytes ?? DEFAULT_CAP_BYTES;
  const now = options.now ?? Date.now;
  // Serialized: two saves racing would each see the other's bytes missing from the total.
  let queue: Promise<unknown> = Promise.resolve();
  const serial = <T>(job: () => Promise<T>): Promise<T> => {
    const run = queue.then(job, job);
    queue = run.catch(() => undefined);
    return run;
  };

  return {
    get kind() { return kind; },
    saveMesh: (name, data, known) => serial(async () => {
      const buffer = data instanceof Blob ? data : ownBuffer(data);
      const size = buffer instanceof Blob ? buffer.size : buffer.byteLength;
      const sha256 = known?.toLowerCase()
        ?? (buffer instanceof Blob ? await hashBlob(buffer, options.subtle) : await hashBytes(buffer, options.subtle));
      const meta: MeshMeta = { name, bytes: size, sha256 };
      if (size > cap) return { ...meta, stored: false, evicted: [] };
      const t = now();
      const existing = await backend.getMeta(sha256);
      const record: MetaRecord = { ...meta, savedAt: existing?.savedAt ?? t, usedAt: t };
      // Make room first: least recently used out, never the file being saved.
      const others = (await backend.allMeta()).filter((m) => m.sha256 !== sha256).sort((a, b) => a.usedAt - b.usedAt);
      let total = others.reduce((sum, m) => sum + m.bytes, 0) + size;
      const evicted: string[] = [];
      for (const m of others) {
        if (total <= cap) break;
        await backend.delete(m.sha256);
        total -= m.bytes;
        evicted.push(m.sha256);
      }
      await backend.put(record, buffer);
      return { ...meta, stored: true, evicted };
    }),
    loadMesh: (sha256) => serial(async () => {
      const key = sha256.toLowerCase();
      const meta = await backend.getMeta(key);
      if (!meta) return null;
      const data = await backend.getData(key);
      if (!data || data.byteLength !== meta.bytes) { await backend.delete(key); return null; }  // half a record: forget it
      await backend.putMeta({ ...meta, usedAt: now() });
      return { name: meta.name, bytes: meta.bytes, sha256: meta.sha256, data, savedAt: meta.savedAt };
    }),
    listMeshes: () => serial(async () => (await backend.allMeta()).sort((a, b) => b.usedAt - a.usedAt)),
    deleteMesh: (sha256) => serial(() => backend.delete(sha256.toLowerCase())),
    totalBytes: () => serial(async () => (await backend.allMeta()).reduce((sum, m) => sum + m.bytes, 0)),
  };
}
