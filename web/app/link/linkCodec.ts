// The link codec: a LinkState <-> the URL fragment. Pure (Node and the browser), and decode never throws.
//
// Format (schema 2):   #s=<version>.<encoding>.<payload>
//   version   the schema number in decimal ("2"); read first, so a newer link is named as such without decoding it
//   encoding  "j": payload = base64url(UTF-8 JSON)
//             "z": payload = base64url(raw DEFLATE (RFC 1951, fflate deflateSync level 9) of the UTF-8 JSON)
//   payload   base64url without padding (RFC 4648 §5)
//   The JSON is the whole LinkState ({v: 2, source, params, display, camera?, education?}) with every key written,
//   so a link keeps its look when a later version changes a default. encodeFragment compresses when the JSON is
//   over COMPRESS_ABOVE characters and the result is shorter.
// Legacy (schema 1): #g=<base64url JSON {v: 1, params, display?, sample?}>, migrated to schema 2 on read.
// Either may share the fragment with other "&"-separated parts (#s=…&x=…).
// Limits: a fragment over MAX_FRAGMENT_CHARS, or JSON over MAX_JSON_BYTES once inflated, is refused (the
// inflate is streamed in small chunks and stopped at the cap, so a deflate bomb costs at most ~1 MB).
import { deflateSync, Inflate } from 'fflate';
import { DEFAULT_SAMPLE } from '../shell/samples';
import { LINK_SCHEMA_VERSION, validateLinkState, type LinkState, type ValidateOptions } from './linkSchema';

export const MAX_FRAGMENT_CHARS = 64 * 1024;
export const MAX_JSON_BYTES = 1024 * 1024;
export const COMPRESS_ABOVE = 200;

export type DecodeResult =
  | { ok: true; state: LinkState; warnings: string[]; version: number }
  | { ok: false; reason: 'absent' | 'damaged' | 'newer'; message: string };

// --- base64url --------------------------------------------------------------------------------------------------

const ALPHABET = 'ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_';
const INDEX = new Int8Array(128).fill(-1);
for (let i = 0; i < ALPHABET.length; i++) INDEX[ALPHABET.charCodeAt(i)] = i;

export function toBase64Url(bytes: Uint8Array): string {
  let out = '';
  let i = 0;
  for (; i + 2 < bytes.length; i += 3) {
    const n = (bytes[i] << 16) | (bytes[i + 1] << 8) | bytes[i + 2];
    out += ALPHABET[n >> 18] + ALPHABET[(n >> 12) & 63] + ALPHABET[(n >> 6) & 63] + ALPHABET[n & 63];
  }
  const rest = bytes.length - i;
  if (rest === 1) {
    const n = bytes[i] << 16;
    out += ALPHABET[n >> 18] + ALPHABET[(n >> 12) & 63];
  } else if (rest === 2) {
    const n = (bytes[i] << 16) | (bytes[i + 1] << 8);
    out += ALPHABET[n >> 18] + ALPHABET[(n >> 12) & 63] + ALPHABET[(n >> 6) & 63];
  }
  return out;
}

/** Strict: only the url alphabet, no padding, no impossible length; null otherwise. */
export function fromBase64Url(text: string): Uint8Array | null {
  if (text.length % 4 === 1) return null;
  const out = new Uint8Array(Math.floor((text.length * 3) / 4));
  let o = 0, acc = 0, bits = 0;
  for (let i = 0; i < text.length; i++) {
    const c = text.charCodeAt(i);
    const d = c < 128 ? INDEX[c] : -1;
    if (d < 0) return null;
    acc = ((acc << 6) | d) & 0xffffff;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out[o++] = (acc >> bits) & 0xff;
    }
  }
  return out;
}

// --- bytes <-> JSON ---------------------------------------------------------------------------------------------

/** Inflate raw DEFLATE, refusing output over `cap` bytes (chunked, so a bomb is stopped early). */
export function inflateCapped(data: Uint8Array, cap: number): { ok: true; bytes: Uint8Array } | { ok: false; why: 'corrupt' | 'too-big' } {
  const parts: Uint8Array[] = [];
  let total = 0;
  let over = false;
  let ended = false;
  try {
    const stream = new Inflate((chunk, final) => {
      total += chunk.length;
      if (total > cap) over = true; else if (chunk.length) parts.push(chunk);
      if (final) ended = true;
    });
    if (data.length === 0) return { ok: false, why: 'corrupt' };
    // ≤ ~1 KB of DEFLATE per push inflates to ≤ ~1 MB (the format's ratio is at most ~1032:1).
    const STEP = 1024;
    for (let i = 0; i < data.length && !over; i += STEP) {
      stream.push(data.subarray(i, Math.min(data.length, i + STEP)), i + STEP >= data.length);
    }
  } catch {
    return { ok: false, why: 'corrupt' };
  }
  if (over) return { ok: false, why: 'too-big' };
  if (!ended) return { ok: false, why: 'corrupt' };
  const bytes = new Uint8Array(total);
  let at = 0;
  for (const p of parts) { bytes.set(p, at); at += p.length; }
  return { ok: true, bytes };
}

const damaged = (why: string): DecodeResult => ({ ok: false, reason: 'damaged', message: `this link is damaged: ${why}` });
const newer = (version: number): DecodeResult => ({
  ok: false,
  reason: 'newer',
  message: `this link was made by a newer hairtubes (schema ${version}); this version reads schemas 1 to ${LINK_SCHEMA_VERSION} — update hairtubes to open it`,
});

function parseJson(bytes: Uint8Array): { ok: true; value: unknown } | { ok: false; result: DecodeResult } {
  if (bytes.length > MAX_JSON_BYTES) return { ok: false, result: damaged('its settings are larger than 1 MB') };
  let text: string;
  try {
    text = new TextDecoder('utf-8', { fatal: true }).decode(bytes);
  } catch {
    return { ok: false, result: damaged('its settings are not UTF-8 text') };
  }
  try {
    return { ok: true, value: JSON.parse(text) as unknown };
  } catch {
    return { ok: false, result: damaged('its settings are not valid JSON (the link may have been cut short)') };
  }
}

// --- migrations -------------------------------------------------------------------------------------------------

/** Turns a schema-n object into a schema-(n+1) object; may add warnings. Input is untrusted (validated after). */
export type Migration = (old: Record<string, unknown>, warnings: string[]) => Record<string, unknown>;

/** MIGRATIONS[n] migrates schema n → n + 1. Schema 3 adds MIGRATIONS[2] and bumps LINK_SCHEMA_VERSION. */
export const MIGRATIONS: Readonly<Record<number, Migration>> = {
  1: (old, warnings) => {
    const out: Record<string, unknown> = { v: 2 };
    if (Object.hasOwn(old, 'params')) out.params = old.params;
    if (Object.hasOwn(old, 'display')) out.display = old.display;
    if (Object.hasOwn(old, 'sample') && old.sample !== undefined) out.source = { kind: 'sample', id: old.sample };
    else {
      // v1 links carried no file: a groom of a dropped mesh was saved without a sample.
      out.source = { kind: 'sample', id: DEFAULT_SAMPLE };
      warnings.push(`this older link names no mesh; opening the sample "${DEFAULT_SAMPLE}"`);
    }
    return out;
  },
};

function isRecord(x: unknown): x is Record<string, unknown> {
  return typeof x === 'object' && x !== null && !Array.isArray(x);
}

/** Migrate a parsed object of schema `version` to the current schema, then validate it. */
function upgradeAndValidate(value: unknown, version: number, options: ValidateOptions): DecodeResult {
  if (!isRecord(value)) return damaged('its settings are not a hairtubes state');
  const warnings: string[] = [];
  let current = value;
  for (let n = version; n < LINK_SCHEMA_VERSION; n++) {
    const migrate = MIGRATIONS[n];
    if (!migrate) return damaged(`schema ${version} cannot be read by this version`);
    current = migrate(current, warnings);
  }
  const validated = validateLinkState(current, options);
  return { ok: true, state: validated.state, warnings: [...warnings, ...validated.warnings], version };
}

// --- fragments --------------------------------------------------------------------------------------------------

/** The `s=` or `g=` part of a fragment ("#s=…", "s=…", "#a=1&s=…"), or null when there is none. */
function findPart(hash: string): { key: 's' | 'g'; value: string } | null {
  const text = hash.startsWith('#') ? hash.slice(1) : hash;
  let legacy: string | null = null;
  for (const part of text.split('&')) {
    if (part.startsWith('s=')) return { key: 's', value: part.slice(2) };
    if (part.startsWith('g=') && legacy === null) legacy = part.slice(2);
  }
  return legacy === null ? null : { key: 'g', value: legacy };
}

/** Whether the fragment holds a hairtubes state at all (damaged or not). */
export function hasLinkState(hash: string): boolean {
  return findPart(hash) !== null;
}

function decodeUnsafe(hash: string, options: ValidateOptions): DecodeResult {
  if (typeof hash !== 'string') return damaged('it is not text');
  if (hash.length > MAX_FRAGMENT_CHARS) {
    return findPart(hash) ? damaged(`it is too long (${hash.length} characters; the limit is 64 KB)`)
      : { ok: false, reason: 'absent', message: 'this link holds no hairtubes settings' };
  }
  const part = findPart(hash);
  if (!part) return { ok: false, reason: 'absent', message: 'this link holds no hairtubes settings' };

  if (part.key === 'g') {
    const bytes = fromBase64Url(part.value);
    if (!bytes) return damaged('its settings are not valid base64url');
    const json = parseJson(bytes);
    if (!json.ok) return json.result;
    if (!isRecord(json.value) || json.value.v !== 1) return damaged('it is not a hairtubes link');
    return upgradeAndValidate(json.value, 1, options);
  }

  const head = /^(\d{1,9})\./.exec(part.value);
  if (!head) return damaged('it does not start with a schema number (expected s=<schema>.<j|z>.<data>)');
  const version = Number(head[1]);
  if (version > LINK_SCHEMA_VERSION) return newer(version);
  if (version < 2) return damaged(`schema ${version} does not use this format`);
  const body = /^\d{1,9}\.([jz])\.([A-Za-z0-9_-]*)$/.exec(part.value);
  if (!body) return damaged('expected s=<schema>.<j|z>.<base64url data>');
  const bytes = fromBase64Url(body[2]);
  if (!bytes) return damaged('its settings are not valid base64url');
  let jsonBytes = bytes;
  if (body[1] === 'z') {
    const inflated = inflateCapped(bytes, MAX_JSON_BYTES);
    if (!inflated.ok) return damaged(inflated.why === 'too-big' ? 'its settings expand to more than 1 MB' : 'its compressed settings are corrupt (the link may have been cut short)');
    jsonBytes = inflated.bytes;
  }
  const json = parseJson(jsonBytes);
  if (!json.ok) return json.result;
  if (!isRecord(json.value)) return damaged('its settings are not a hairtubes state');
  const inner = json.value.v;
  if (typeof inner === 'number' && Number.isInteger(inner) && inner > LINK_SCHEMA_VERSION) return newer(inner);
  // A missing v is reported by the validator; a different one means the parts of the link do not belong together.
  if (inner !== undefined && inner !== version) {
    return damaged(`it says schema ${version} but its settings say ${typeof inner === 'number' ? inner : `a ${typeof inner}`}`);
  }
  return upgradeAndValidate(json.value, version, options);
}

/**
 * The state in a URL fragment: {ok: true, state, warnings} (a valid state, maybe with defaults filled in) or
 * {ok: false, reason, message}: 'absent' (no hairtubes part), 'damaged', 'newer'. Never throws.
 */
export function decodeFragment(hash: string, options: ValidateOptions = {}): DecodeResult {
  try {
    return decodeUnsafe(hash, options);
  } catch (error) {
    return damaged(`it could not be read (${error instanceof Error ? error.message : String(error)})`.slice(0, 300));
  }
}

/**
 * The fragment for a state, "#s=2.z.…". The state goes through validateLinkState first: the link holds every key
 * in schema order (the same state always gives the same fragment) and never a value the decoder would refuse
 * (an invalid one is written as its default).
 */
export function encodeFragment(state: LinkState, compressAbove = COMPRESS_ABOVE): string {
  const json = JSON.stringify(validateLinkState(state).state);
  const bytes = new TextEncoder().encode(json);
  if (json.length > compressAbove) {
    const packed = deflateSync(bytes, { level: 9 });
    if (packed.length < bytes.length) return `#s=${LINK_SCHEMA_VERSION}.z.${toBase64Url(packed)}`;
  }
  return `#s=${LINK_SCHEMA_VERSION}.j.${toBase64Url(bytes)}`;
}
