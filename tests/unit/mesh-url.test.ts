// Meshes from URLs (web/app/meshUrl.ts): only https without credentials, and every failure a sentence that names
// the URL and says what to do (CORS/network, HTTP status, size).
import { describe, expect, it } from 'vitest';
import { checkMeshUrl, fetchMeshUrl, meshNameFromUrl } from '../../web/app/link/meshUrl';

const ok = (bytes: Uint8Array, headers: Record<string, string> = {}) =>
  (async () => new Response(new Blob([bytes as Uint8Array<ArrayBuffer>]), { status: 200, headers })) as unknown as typeof fetch;

describe('mesh URLs', () => {
  it('accepts https only, without credentials', () => {
    expect(checkMeshUrl('https://example.com/a/lock.obj').href).toBe('https://example.com/a/lock.obj');
    expect(() => checkMeshUrl('http://example.com/lock.obj')).toThrow(/Only https/);
    expect(() => checkMeshUrl('javascript:alert(1)')).toThrow(/Only https/);
    expect(() => checkMeshUrl('https://user:pw@example.com/lock.obj')).toThrow(/user name or password/);
    expect(() => checkMeshUrl('not a url')).toThrow(/not a URL/);
    expect(() => checkMeshUrl(`https://example.com/${'a'.repeat(2100)}.obj`)).toThrow(/2048/);
  });

  it('names the mesh by its last path segment', () => {
    expect(meshNameFromUrl('https://example.com/hair/My%20Lock.ply?x=1')).toBe('My Lock.ply');
    expect(meshNameFromUrl('https://example.com/download')).toBe('mesh.obj');
  });

  it('fetches the bytes, and explains network/CORS failures, HTTP errors and empty files', async () => {
    const bytes = new TextEncoder().encode('v 0 0 0\n');
    expect(await fetchMeshUrl('https://example.com/a.obj', ok(bytes))).toEqual(bytes);
    const refused = (async () => { throw new TypeError('Failed to fetch'); }) as unknown as typeof fetch;
    await expect(fetchMeshUrl('https://example.com/a.obj', refused)).rejects.toThrow(/cross-origin requests \(CORS\).*drop it/);
    const missing = (async () => new Response('nope', { status: 404, statusText: 'Not Found' })) as unknown as typeof fetch;
    await expect(fetchMeshUrl('https://example.com/a.obj', missing)).rejects.toThrow(/HTTP 404 Not Found/);
    await expect(fetchMeshUrl('https://example.com/a.obj', ok(new Uint8Array(0)))).rejects.toThrow(/empty/);
    const huge = ok(bytes, { 'content-length': String(600 * 1024 * 1024) });
    await expect(fetchMeshUrl('https://example.com/a.obj', huge)).rejects.toThrow(/limit is 512 MB/);
  });
});
