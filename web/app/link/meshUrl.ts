// Meshes from https URLs (a link's mesh source, File → Open mesh from URL). The URL is untrusted input: https
// only, no credentials, a size cap, and every failure is a sentence that says what to do instead.
import { checkSize, extensionOf, MAX_FILE_BYTES } from '../../io/loaders';

export class MeshUrlError extends Error {
  constructor(message: string) {
    super(message);
    this.name = 'MeshUrlError';
  }
}

/** The URL, checked: https, no user:password@, at most 2048 characters (the link schema's rule). */
export function checkMeshUrl(text: string): URL {
  let url: URL;
  try {
    url = new URL(text);
  } catch {
    throw new MeshUrlError(`"${text.slice(0, 200)}" is not a URL.`);
  }
  if (url.protocol !== 'https:') throw new MeshUrlError(`Only https URLs can be opened (got ${url.protocol.replace(':', '')}).`);
  if (url.username || url.password) throw new MeshUrlError('A mesh URL must not carry a user name or password.');
  if (url.href.length > 2048) throw new MeshUrlError('The mesh URL is longer than 2048 characters.');
  return url;
}

/** The file name a URL's mesh is shown (and typed) by: its last path segment, else mesh.obj. */
export function meshNameFromUrl(text: string): string {
  try {
    const last = decodeURIComponent(new URL(text).pathname.split('/').pop() ?? '');
    return extensionOf(last) ? last.slice(0, 255) : 'mesh.obj';
  } catch {
    return 'mesh.obj';
  }
}

/** Fetch the bytes; rejects with a MeshUrlError naming the URL and the reason (CORS/network, HTTP status, size). */
export async function fetchMeshUrl(text: string, fetchImpl: typeof fetch = fetch): Promise<Uint8Array> {
  const url = checkMeshUrl(text);
  let response: Response;
  try {
    response = await fetchImpl(url.href, { mode: 'cors', credentials: 'omit', redirect: 'follow' });
  } catch {
    // The browser does not say which: a CORS refusal and an unreachable host look the same to a page.
    throw new MeshUrlError(
      `Could not fetch ${url.href}: the server is unreachable or does not allow cross-origin requests (CORS). ` +
        'Download the file and drop it on the page instead.',
    );
  }
  if (!response.ok) throw new MeshUrlError(`Could not fetch ${url.href}: HTTP ${response.status} ${response.statusText}`.trim() + '.');
  const declared = Number(response.headers.get('content-length') ?? '0');
  if (declared > MAX_FILE_BYTES) checkSize(meshNameFromUrl(url.href), declared);
  const bytes = new Uint8Array(await response.arrayBuffer());
  checkSize(meshNameFromUrl(url.href), bytes.byteLength);
  return bytes;
}
