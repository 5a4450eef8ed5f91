// The local mesh store (in-memory backend: Node has no IndexedDB): fingerprints, LRU eviction by size, and the
// "is this the file the link expects" check.
import { describe, expect, it } from 'vitest';
import { checkDroppedFile, checkMeshMatch, createMeshStore, hashBlob, hashBytes, memoryBackend } from '../../web/app/link/meshStore';

const bytes = (n: number, fill = 1): Uint8Array => new Uint8Array(n).fill(fill);
const ABC_SHA256 = 'ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad';
const EMPTY_SHA256 = 'e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855';

/** A clock the test advances, so the LRU order does not depend on the machine's speed. */
function clock(): () => number {
  let t = 1000;
  return () => ++t;
}

describe('mesh store: fingerprints', () => {
  it('hashes with SHA-256 (known vectors), from a buffer or a view', async () => {
    expect(await hashBytes(new TextEncoder().encode('abc'))).toBe(ABC_SHA256);
    expect(await hashBytes(new ArrayBuffer(0))).toBe(EMPTY_SHA256);
    const padded = new Uint8Array([0, 0x61, 0x62, 0x63, 0]);
    expect(await hashBytes(padded.subarray(1, 4))).toBe(ABC_SHA256);
  });

  it('says why it cannot hash without crypto.subtle', async () => {
    await expect(hashBytes(bytes(3), undefined as never)).resolves.toMatch(/^[0-9a-f]{64}$/);  // default = global subtle
    await expect(hashBytes(bytes(3), null as never)).rejects.toThrow(/crypto\.subtle.*https or from localhost/);
  });
});

describe('mesh store: save and load', () => {
  it('uses memory when there is no IndexedDB (Node)', () => {
    expect(createMeshStore().kind).toBe('memory');
    expect(createMeshStore({ indexedDB: null }).kind).toBe('memory');
  });

  it('goes on in memory when IndexedDB fails at run time', async () => {
    const refusing = { open() { throw new DOMException('denied', 'SecurityError'); } } as unknown as IDBFactory;
    const store = createMeshStore({ indexedDB: refusing, now: clock() });
    expect(store.kind).toBe('indexeddb');
    const saved = await store.saveMesh('a.obj', bytes(4));
    expect(saved.stored).toBe(true);
    expect(store.kind).toBe('memory');
    expect((await store.loadMesh(saved.sha256))?.name).toBe('a.obj');
  });

  it('round-trips a mesh by its sha256, as a copy', async () => {
    const store = createMeshStore({ indexedDB: null, now: clock() });
    const data = new TextEncoder().encode('abc');
    const saved = await store.saveMesh('mesh.obj', data);
    expect(saved).toEqual({ name: 'mesh.obj', bytes: 3, sha256: ABC_SHA256, stored: true, evicted: [] });
    data[0] = 0;  // the caller's buffer is not the stored one
    const loaded = await store.loadMesh(ABC_SHA256.toUpperCase());
    expect(loaded).toMatchObject({ name: 'mesh.obj', bytes: 3, sha256: ABC_SHA256 });
    expect(new TextDecoder().decode(loaded!.data)).toBe('abc');
    new Uint8Array(loaded!.data)[0] = 0;  // nor is a loaded one
    expect(new TextDecoder().decode((await store.loadMesh(ABC_SHA256))!.data)).toBe('abc');
    expect(await store.loadMesh('0'.repeat(64))).toBeNull();
  });

  it('stores a Blob (a dropped file) as it is: hashed unless the hash is given, loaded back as bytes', async () => {
    const store = createMeshStore({ indexedDB: null, now: clock() });
    expect(await hashBlob(new Blob(['abc']))).toBe(ABC_SHA256);
    const saved = await store.saveMesh('drop.obj', new File(['abc'], 'drop.obj'));
    expect(saved).toEqual({ name: 'drop.obj', bytes: 3, sha256: ABC_SHA256, stored: true, evicted: [] });
    expect(new TextDecoder().decode((await store.loadMesh(ABC_SHA256))!.data)).toBe('abc');
    // The caller's hash (already computed for the link) is the key; no second digest.
    const given = 'f'.repeat(64);
    expect(await store.saveMesh('other.obj', new Blob(['xyz']), given.toUpperCase())).toMatchObject({ sha256: given, bytes: 3 });
    expect(new TextDecoder().decode((await store.loadMesh(given))!.data)).toBe('xyz');
  });

  it('keeps one record per contents (the latest name, the first savedAt)', async () => {
    const store = createMeshStore({ indexedDB: null, now: clock() });
    await store.saveMesh('a.obj', bytes(10));
    const first = (await store.listMeshes())[0];
    await store.saveMesh('renamed.obj', bytes(10));
    const list = await store.listMeshes();
    expect(list).toHaveLength(1);
    expect(list[0]).toMatchObject({ name: 'renamed.obj', savedAt: first.savedAt });
    expect(list[0].usedAt).toBeGreaterThan(first.usedAt);
    expect(await store.totalBytes()).toBe(10);
  });

  it('evicts the least recently used meshes past the size cap', async () => {
    const store = createMeshStore({ indexedDB: null, capBytes: 100, now: clock() });
    const a = await store.saveMesh('a.obj', bytes(40, 1));
    const b = await store.saveMesh('b.obj', bytes(40, 2));
    await store.loadMesh(a.sha256);  // a is now more recent than b
    const c = await store.saveMesh('c.obj', bytes(40, 3));
    expect(c.evicted).toEqual([b.sha256]);
    expect(await store.loadMesh(b.sha256)).toBeNull();
    expect((await store.listMeshes()).map((m) => m.name)).toEqual(['c.obj', 'a.obj']);
    expect(await store.totalBytes()).toBe(80);
    const d = await store.saveMesh('d.obj', bytes(100, 4));  // exactly the cap: everything else goes
    expect(d.evicted.sort()).toEqual([a.sha256, c.sha256].sort());
    expect(await store.totalBytes()).toBe(100);
  });

  it('does not keep a file larger than the cap (and evicts nothing for it)', async () => {
    const store = createMeshStore({ indexedDB: null, capBytes: 50, now: clock() });
    await store.saveMesh('small.obj', bytes(20));
    const big = await store.saveMesh('big.obj', bytes(51, 9));
    expect(big).toMatchObject({ stored: false, evicted: [], bytes: 51 });
    expect(await store.loadMesh(big.sha256)).toBeNull();
    expect(await store.totalBytes()).toBe(20);
  });

  it('serializes concurrent saves, so the cap holds', async () => {
    const store = createMeshStore({ indexedDB: null, capBytes: 100, now: clock() });
    await Promise.all(Array.from({ length: 10 }, (_, i) => store.saveMesh(`m${i}.obj`, bytes(30, i + 1))));
    expect(await store.totalBytes()).toBeLessThanOrEqual(100);
    expect((await store.listMeshes()).map((m) => m.name)).toEqual(['m9.obj', 'm8.obj', 'm7.obj']);
  });

  it('deletes, and forgets a record whose bytes went missing', async () => {
    const backend = memoryBackend();
    const store = createMeshStore({ backend, now: clock() });
    const a = await store.saveMesh('a.obj', bytes(5));
    await store.deleteMesh(a.sha256);
    expect(await store.loadMesh(a.sha256)).toBeNull();
    const b = await store.saveMesh('b.obj', bytes(6));
    const meta = await backend.getMeta(b.sha256);
    await backend.put(meta!, new ArrayBuffer(2));  // torn record
    expect(await store.loadMesh(b.sha256)).toBeNull();
    expect(await store.listMeshes()).toEqual([]);
  });
});

describe('mesh store: does the dropped file match the link?', () => {
  const expected = { name: 'mesh.obj', bytes: 123456, sha256: '1a2b3c4d'.repeat(8) };

  it('matches on contents, and notes a different name', () => {
    expect(checkMeshMatch({ ...expected }, expected)).toEqual({ ok: true, renamed: false });
    expect(checkMeshMatch({ ...expected, name: 'copy.obj', sha256: expected.sha256.toUpperCase() }, expected))
      .toEqual({ ok: true, renamed: true, message: 'copy.obj has the same contents as the link\'s mesh.obj' });
  });

  it('says what was expected and what came', () => {
    expect(checkMeshMatch({ name: 'other.obj', bytes: 1234, sha256: '9f8e7d6c'.repeat(8) }, expected)).toEqual({
      ok: false,
      message: 'expected mesh.obj (123,456 bytes, sha256 1a2b3c4d…), got other.obj (1,234 bytes, sha256 9f8e7d6c…)',
    });
    expect(checkMeshMatch({ ...expected, sha256: '0'.repeat(64) }, expected).ok).toBe(false);
  });

  it('checks a dropped file (hashing only when the size agrees)', async () => {
    const file = (name: string, text: string) => ({ name, arrayBuffer: async () => new TextEncoder().encode(text).buffer as ArrayBuffer });
    const want = { name: 'abc.obj', bytes: 3, sha256: ABC_SHA256 };
    expect(await checkDroppedFile(file('abc.obj', 'abc'), want)).toMatchObject({ ok: true, renamed: false, meta: want });
    expect(await checkDroppedFile(file('abd.obj', 'abd'), want)).toMatchObject({ ok: false, message: expect.stringMatching(/^expected abc\.obj \(3 bytes, sha256 ba7816bf…\), got abd\.obj \(3 bytes, sha256 [0-9a-f]{8}…\)$/) });
    const longer = await checkDroppedFile(file('abcd.obj', 'abcd'), want);
    expect(longer).toMatchObject({ ok: false, message: 'expected abc.obj (3 bytes, sha256 ba7816bf…), got abcd.obj (4 bytes)' });
  });
});
