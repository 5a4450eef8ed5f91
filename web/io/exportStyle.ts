// The groom's params as a style file ("hairtubes-style" v1): pretty JSON that the CLI's `--style FILE.json` reads.
//
//   { "format": "hairtubes-style", "version": 1, "params": { …the params object… }, …meta }
//
// `params` holds the params object's own keys and nothing else, so it can be handed to setParams as it is. A
// reader takes the `params` member when `format` is present and the whole object otherwise (a bare params object
// has no `format` key) — readStyleJson does exactly that. Object keys are written sorted (arrays keep their order)
// so the same params always give the same bytes, whatever order a patch set them in, and two saves diff cleanly.

import { nestsDeeperThan, PARAMS_TOO_DEEP } from '../core/params';

export const STYLE_FORMAT = 'hairtubes-style';
export const STYLE_VERSION = 1;

const RESERVED = new Set(['format', 'version', 'params']);

type Json = null | boolean | number | string | Json[] | { [key: string]: Json };

/** A JSON-only deep copy with sorted keys; throws a TypeError naming the first value JSON cannot hold faithfully. */
function canonical(value: unknown, path: string): Json {
  if (value === null || typeof value === 'boolean' || typeof value === 'string') return value;
  if (typeof value === 'number') {
    // JSON.stringify would write null, and the core would then reject (or worse, default) the key.
    if (!Number.isFinite(value)) throw new TypeError(`style: ${path} is ${value}, not a finite number`);
    return value;
  }
  if (Array.isArray(value)) return value.map((v, i) => canonical(v, `${path}[${i}]`));
  if (typeof value === 'object' && (Object.getPrototypeOf(value) === Object.prototype || Object.getPrototypeOf(value) === null)) {
    const out: { [key: string]: Json } = {};
    for (const key of Object.keys(value).sort()) {
      const v = (value as Record<string, unknown>)[key];
      if (v !== undefined) out[key] = canonical(v, `${path}.${key}`); // an unset optional key is absent, as in JSON
    }
    return out;
  }
  throw new TypeError(`style: ${path} is a ${typeof value === 'object' ? (value as object).constructor?.name ?? 'object' : typeof value}, not JSON`);
}

function isPlainObject(value: unknown): value is Record<string, unknown> {
  return typeof value === 'object' && value !== null && !Array.isArray(value);
}

/**
 * The style document as text (2-space indentation, trailing newline). `meta` adds top-level members after
 * `params` (e.g. {app: 'hairtubes', mesh: 'braid.obj'}); it may not redefine format, version or params.
 */
export function exportStyleJson(params: object, meta: object = {}): string {
  if (!isPlainObject(params)) throw new TypeError('style: params must be a plain object');
  if (!isPlainObject(meta)) throw new TypeError('style: meta must be a plain object');
  for (const key of Object.keys(meta)) {
    if (RESERVED.has(key)) throw new TypeError(`style: meta may not set '${key}'`);
  }
  const doc: Record<string, Json> = { format: STYLE_FORMAT, version: STYLE_VERSION, params: canonical(params, 'params') };
  const extra = canonical(meta, 'meta') as Record<string, Json>;
  for (const key of Object.keys(extra)) doc[key] = extra[key];
  return `${JSON.stringify(doc, null, 2)}\n`;
}

/**
 * The params of a style file's text: the `params` member of a hairtubes-style document, or a bare params object.
 * Throws a SyntaxError for invalid JSON and a TypeError for anything else it cannot read.
 */
export function readStyleJson(text: string): Record<string, unknown> {
  const value: unknown = JSON.parse(text);
  if (nestsDeeperThan(value)) throw new TypeError(`style: ${PARAMS_TOO_DEEP}`);
  if (!isPlainObject(value)) throw new TypeError('style: expected a params object or a hairtubes-style document');
  if (!('format' in value)) return value;
  if (value.format !== STYLE_FORMAT) throw new TypeError(`style: unknown format ${JSON.stringify(value.format)}`);
  if (typeof value.version !== 'number' || !Number.isInteger(value.version) || value.version < 1 || value.version > STYLE_VERSION) {
    throw new TypeError(`style: unsupported ${STYLE_FORMAT} version ${JSON.stringify(value.version)} (this build reads 1…${STYLE_VERSION})`);
  }
  if (!isPlainObject(value.params)) throw new TypeError('style: the document has no params object');
  return value.params;
}
