// Share links and autosave: the params and display settings (and which sample) in the URL hash
// (#g=<base64url JSON>), mirrored to localStorage so a reload never loses a groom in progress. A link wins over the
// autosave; a malformed link is reported and ignored.
import type { GroomParams } from '../core/session';
import type { DisplaySettings } from './state';

export interface SavedGroom {
  v: 1;
  params: Partial<GroomParams>;
  display?: Partial<DisplaySettings>;
  sample?: string;
}

const STORAGE_KEY = 'hairtubes.groom.v1';

export function encodeGroom(saved: SavedGroom): string {
  const bytes = new TextEncoder().encode(JSON.stringify(saved));
  let binary = '';
  for (const b of bytes) binary += String.fromCharCode(b);
  return btoa(binary).replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');
}

export function decodeGroom(text: string): SavedGroom {
  const b64 = text.replace(/-/g, '+').replace(/_/g, '/');
  const binary = atob(b64 + '='.repeat((4 - (b64.length % 4)) % 4));
  const bytes = Uint8Array.from(binary, (c) => c.charCodeAt(0));
  const value = JSON.parse(new TextDecoder().decode(bytes)) as SavedGroom;
  if (!value || typeof value !== 'object' || value.v !== 1 || typeof value.params !== 'object') throw new Error('not a hairtubes groom link');
  return value;
}

/**
 * Copy into `target` only the keys it already has, and only values of the same kind (number, string, boolean,
 * array, plain object): a link or an autosave is untrusted text, and a wrong-typed value must not reach the
 * viewer or the panel. Finite numbers only; nested objects are checked the same way, one level down. Returns the
 * keys that were refused (for a message). The core validates ranges of the params again.
 */
export function assignKnown(target: object, source: unknown): string[] {
  const refused: string[] = [];
  if (!source || typeof source !== 'object' || Array.isArray(source)) return refused;
  const into = target as Record<string, unknown>;
  for (const [key, value] of Object.entries(source as Record<string, unknown>)) {
    if (!Object.prototype.hasOwnProperty.call(into, key)) { refused.push(key); continue; }
    const current = into[key];
    const sameKind =
      Array.isArray(current) ? Array.isArray(value)
      : current !== null && typeof current === 'object' ? value !== null && typeof value === 'object' && !Array.isArray(value)
      : typeof value === typeof current && (typeof value !== 'number' || Number.isFinite(value));
    if (!sameKind) { refused.push(key); continue; }
    if (Array.isArray(value)) into[key] = JSON.parse(JSON.stringify(value)) as unknown;  // a plain copy, no shared refs
    else if (typeof value === 'object') {
      const copy = JSON.parse(JSON.stringify(current)) as object;
      refused.push(...assignKnown(copy, value).map((k) => `${key}.${k}`));
      into[key] = copy;
    } else into[key] = value;
  }
  return refused;
}

/** The groom in the URL hash, if any (throws for a malformed one). */
export function readLink(hash = location.hash): SavedGroom | null {
  const match = /(?:^#|&)g=([A-Za-z0-9_-]+)/.exec(hash);
  return match ? decodeGroom(match[1]) : null;
}

export function linkFor(saved: SavedGroom): string {
  return `${location.origin}${location.pathname}${location.search}#g=${encodeGroom(saved)}`;
}

export function readAutosave(): SavedGroom | null {
  try {
    const text = localStorage.getItem(STORAGE_KEY);
    return text ? decodeGroom(text) : null;
  } catch {
    return null;
  }
}

export function writeAutosave(saved: SavedGroom): void {
  try {
    localStorage.setItem(STORAGE_KEY, encodeGroom(saved));
    history.replaceState(null, '', `#g=${encodeGroom(saved)}`);
  } catch {
    // Private mode or quota: the groom still works, it just is not remembered.
  }
}
