// How hairtubes 0.1 wrote a groom link (#g=<base64url JSON>): the fixture for the v1 → v2 migration tests.
// The app no longer writes this format; it only reads it (web/app/linkCodec.ts).
export interface SavedGroomV1 {
  v: 1;
  params: Record<string, unknown>;
  display?: Record<string, unknown>;
  sample?: string;
}

export function encodeGroom(saved: SavedGroomV1 | Record<string, unknown>): string {
  const bytes = new TextEncoder().encode(JSON.stringify(saved));
  let binary = '';
  for (const b of bytes) binary += String.fromCharCode(b);
  return btoa(binary).replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');
}
