// The style-link state, schema 2: what a link (or the autosave) carries — mesh source, every groom parameter,
// the display settings, the camera and the education step — as valibot schemas, and a lenient validator.
//
// A link is untrusted text. validateLinkState keeps every valid key and falls back to the default, per key, for
// the rest (with a warning naming it): a damaged link opens as much of the groom as survived. Unknown keys are
// dropped with a warning. The output is built only from schema outputs and defaults, so no key of the input
// (__proto__, constructor, …) can reach an object of the app. Params come from the core's table (params.h).
import * as v from 'valibot';
import { EDUCATION_STEPS, type EducationStep } from '../../viewer/displayTypes';
import { CORE_SCHEMA } from '../../core/coreSchema';
import { MAX_TUBE_ID, type GroomParams, type ParamSchema, type ParamSpec } from '../../core/params';
import { DEFAULT_SAMPLE } from '../shell/samples';
import { defaultDisplay, defaultParams, type DisplaySettings } from '../state/state';

export const LINK_SCHEMA_VERSION = 2;

// --- leaves -------------------------------------------------------------------------------------------------------

const range = (lo: number, hi: number) => `must be a number from ${lo} to ${hi}`;

/** A finite number in [lo, hi]. */
function num(lo: number, hi: number) {
  const m = range(lo, hi);
  return v.pipe(v.number(m), v.finite(m), v.minValue(lo, m), v.maxValue(hi, m));
}

/** An integer in [lo, hi] (hi ≤ 2^53 − 1). */
function int(lo: number, hi: number) {
  const m = `must be an integer from ${lo} to ${hi}`;
  return v.pipe(v.number(m), v.safeInteger(m), v.minValue(lo, m), v.maxValue(hi, m));
}

const bool = v.boolean('must be true or false');

function oneOf<const T extends readonly [string, ...string[]]>(options: T) {
  return v.picklist(options, `must be one of ${options.map((o) => `"${o}"`).join(', ')}`);
}

/**
 * Lists whose items are checked one by one when the whole list fails: a bad tube id in `flip` drops that id,
 * not every flip. Registered here so the lenient walker knows the item schema and the cap.
 */
const LISTS = new WeakMap<object, { item: v.GenericSchema; max: number }>();

function list<const TItem extends v.GenericSchema>(item: TItem, max: number, what: string) {
  const schema = v.pipe(v.array(item, `must be a list of ${what}`), v.maxLength(max, `must hold at most ${max} ${what}`));
  LISTS.set(schema, { item, max });
  return schema;
}

export const RampSchema = v.object({
  keys: v.pipe(
    v.array(v.tuple([num(0, 1), num(0, 1e6)], 'each key is [x, y] with x in 0..1 and y in 0..1e6'), 'must be a list of [x, y] keys'),
    v.minLength(1, 'must hold 1 to 64 keys'),
    v.maxLength(64, 'must hold 1 to 64 keys'),
  ),
  interp: oneOf(['linear', 'smooth']),
});

const UINT53 = Number.MAX_SAFE_INTEGER;

// --- params: built from the core's parameter table (web/core/coreSchema.ts), key by key ----------------------------

function leafSchema(spec: ParamSpec): v.GenericSchema {
  const lo = spec.min ?? 0, hi = spec.max ?? 0, max = spec.maxItems ?? 0;
  switch (spec.type) {
    case 'number': return num(lo, hi);
    case 'integer': return int(lo, hi);
    case 'integerOrAuto': return v.union([v.literal('auto'), int(lo, hi)], `must be "auto" or an integer from ${lo} to ${hi}`);
    case 'boolean': return bool;
    case 'enum': return oneOf((spec.options ?? []) as [string, ...string[]]);
    case 'ramp': return RampSchema;
    case 'tubeIds': return list(int(0, MAX_TUBE_ID), max, 'tube ids (integers ≥ 0)');
    case 'tubeCells':
      return list(v.tuple([int(0, MAX_TUBE_ID), int(lo, hi)], `each entry is [tube id, cells ${lo}..${hi}]`), max, '[tube id, cells] entries');
    case 'sites':
      return list(
        v.pipe(v.tuple([num(-1, 1), num(-1, 1)], 'each site is [x, y] in the unit disc'),
          v.check(([x, y]) => x * x + y * y <= 1 + 1e-12, 'each site is [x, y] in the unit disc')),
        max, 'sites',
      );
  }
}

/** One v.object over the schema's keys; dotted keys ("frizz.amplitude") become nested objects. */
function paramsSchemaOf(schema: ParamSchema): v.GenericSchema<unknown, GroomParams> {
  const top: Record<string, v.GenericSchema> = {};
  const groups = new Map<string, Record<string, v.GenericSchema>>();
  for (const spec of schema.params) {
    const [head, tail] = spec.key.split('.');
    if (tail === undefined) { top[head] = leafSchema(spec); continue; }
    if (!groups.has(head)) groups.set(head, {});
    groups.get(head)![tail] = leafSchema(spec);
  }
  for (const [head, entries] of groups) top[head] = v.object(entries);
  return v.object(top) as unknown as v.GenericSchema<unknown, GroomParams>;
}

export const ParamsSchema = paramsSchemaOf(CORE_SCHEMA);

// --- display ------------------------------------------------------------------------------------------------------

const color = v.pipe(v.string('must be a colour like "#3b2314"'), v.regex(/^#[0-9a-fA-F]{6}$/, 'must be a colour like "#3b2314"'));

export const DisplaySchema = v.object({
  mode: oneOf(['fast', 'shaded']),
  percent: num(0, 100),
  rootColor: color,
  tipColor: color,
  width: num(0.01, 100),
  minPixels: num(0, 16),
  mesh: oneOf(['hidden', 'wireframe', 'translucent']),
  fieldColors: bool,
  isolines: bool,
  rings: bool,
  medialAxes: bool,
  rootTipMarkers: bool,
  colorSource: oneOf(['gradient', 'mesh', 'texture', 'clump']),
  fracturePattern: bool,
  subTubes: bool,
});

// --- source, camera, education --------------------------------------------------------------------------------------

/** https only, ≤ 2048 characters, no user:password@ (a link must never carry credentials). Normalized to href. */
function httpsUrl(input: string): boolean {
  if (input.length > 2048) return false;
  try {
    const url = new URL(input);
    return url.protocol === 'https:' && url.username === '' && url.password === '' && url.href.length <= 2048;
  } catch {
    return false;
  }
}

export const SourceSchema = v.variant('kind', [
  v.object({
    kind: v.literal('sample'),
    id: v.pipe(v.string('must be a sample id'), v.regex(/^[A-Za-z0-9_-]{1,64}$/, 'must be a sample id (letters, digits, _ and -)')),
  }, 'must be {kind: "sample", id}'),
  v.object({
    kind: v.literal('url'),
    url: v.pipe(
      v.string('must be an https URL'),
      v.check(httpsUrl, 'must be an https URL (at most 2048 characters, no user name or password)'),
      v.transform((s) => new URL(s).href),
    ),
  }, 'must be {kind: "url", url}'),
  v.object({
    kind: v.literal('file'),
    name: v.pipe(v.string('must be a file name'), v.minLength(1, 'must be 1 to 255 characters'), v.maxLength(255, 'must be 1 to 255 characters')),
    bytes: int(0, UINT53),
    sha256: v.pipe(v.string('must be 64 hex digits'), v.regex(/^[0-9a-fA-F]{64}$/, 'must be 64 hex digits'), v.toLowerCase()),
  }, 'must be {kind: "file", name, bytes, sha256}'),
], 'must be {kind: "sample" | "url" | "file", …}');

const finite = v.pipe(v.number('must be a finite number'), v.finite('must be a finite number'));
const vec3 = v.tuple([finite, finite, finite], 'must be [x, y, z] with finite numbers');

export const CameraSchema = v.object({
  position: vec3,
  target: vec3,
  fov: v.optional(v.pipe(finite, v.gtValue(0, 'must be between 0 and 180 degrees'), v.ltValue(180, 'must be between 0 and 180 degrees'))),
}, 'must be {position: [x, y, z], target: [x, y, z], fov?}');

export { EDUCATION_STEPS };
export const EducationSchema = v.object({ step: oneOf(EDUCATION_STEPS) }, 'must be {step}');

/** The whole state, strict (all keys present, nothing unknown is kept): what validateLinkState returns. */
export const LinkStateSchema = v.object({
  v: v.literal(LINK_SCHEMA_VERSION),
  source: SourceSchema,
  params: ParamsSchema,
  display: DisplaySchema,
  camera: v.optional(CameraSchema),
  education: v.optional(EducationSchema),
});

export type Ramp = v.InferOutput<typeof RampSchema>;
export type LinkParams = v.InferOutput<typeof ParamsSchema>;
export type LinkDisplay = v.InferOutput<typeof DisplaySchema>;
export type LinkSource = v.InferOutput<typeof SourceSchema>;
export type LinkCamera = v.InferOutput<typeof CameraSchema>;
export type LinkEducation = v.InferOutput<typeof EducationSchema>;
export type { EducationStep };
export type LinkState = v.InferOutput<typeof LinkStateSchema>;

// The link must stay able to carry every DisplaySettings key: this fails to compile when the viewer's settings
// grow a key the schema lacks (or change a key's type). Params are the core's table itself.
type Covers<TSchema, TApp> = TSchema extends TApp ? true : never;
const displayCovered: Covers<LinkDisplay, DisplaySettings> = true;
void displayCovered;

// --- defaults -----------------------------------------------------------------------------------------------------

export function defaultLinkParams(): LinkParams {
  return defaultParams() as LinkParams;
}

export function defaultLinkDisplay(): LinkDisplay {
  return defaultDisplay() as LinkDisplay;
}

export function defaultLinkState(): LinkState {
  return { v: LINK_SCHEMA_VERSION, source: { kind: 'sample', id: DEFAULT_SAMPLE }, params: defaultLinkParams(), display: defaultLinkDisplay() };
}

// --- the lenient validator ------------------------------------------------------------------------------------------

export interface ValidateOptions {
  /** Sample ids the app knows (the manifest); a link naming another falls back to the default sample. */
  knownSamples?: readonly string[];
}

export interface Validated {
  state: LinkState;
  warnings: string[];
}

const MAX_WARNINGS = 40;

class Warnings {
  readonly list: string[] = [];
  private dropped = 0;
  add(text: string): void {
    if (this.list.length < MAX_WARNINGS) this.list.push(text.length > 300 ? `${text.slice(0, 299)}…` : text);
    else this.dropped++;
  }
  done(): string[] {
    return this.dropped ? [...this.list, `…and ${this.dropped} more problems`] : this.list;
  }
}

function isRecord(x: unknown): x is Record<string, unknown> {
  return typeof x === 'object' && x !== null && !Array.isArray(x);
}

/** A key as it may appear in a message: short, printable. */
function keyName(key: string): string {
  const clean = key.replace(/[^\x20-\x7e]/g, '?');
  return clean.length > 40 ? `${clean.slice(0, 39)}…` : clean;
}

/** A value as it may appear in a message, without walking it (it may be huge or deeply nested). */
function preview(x: unknown): string {
  if (typeof x === 'string') return x.length > 24 ? `"${keyName(x.slice(0, 24))}…" (${x.length} characters)` : `"${keyName(x)}"`;
  if (typeof x === 'number' || typeof x === 'boolean' || x === null) return String(x);
  if (Array.isArray(x)) {
    if (x.length <= 4 && x.every((e) => typeof e === 'number' || typeof e === 'string' || typeof e === 'boolean')) {
      return `[${x.map(preview).join(', ')}]`;
    }
    return `a list of ${x.length}`;
  }
  if (isRecord(x)) return 'an object';
  return typeof x;
}

/** A default (trusted data) for a message: " 1.5", or nothing when it is long. */
function showDefault(x: unknown): string {
  const text = JSON.stringify(x);
  return text !== undefined && text.length <= 60 ? ` ${text}` : '';
}

function firstMessage(issues: readonly v.BaseIssue<unknown>[]): string {
  // The first issue: every schema here carries its own message, so it reads as "must be …".
  return issues[0]?.message ?? 'is not valid';
}

function plainCopy<T>(x: T): T {
  return x === undefined ? x : (JSON.parse(JSON.stringify(x)) as T);
}

type ObjectLike = v.ObjectSchema<v.ObjectEntries, v.ErrorMessage<v.ObjectIssue> | undefined>;

function isObjectSchema(schema: v.GenericSchema): schema is ObjectLike {
  return schema.type === 'object' && 'entries' in schema;
}

/**
 * Walk `schema` over `input`: objects key by key (missing keys take the default silently, unknown keys are
 * reported), leaves with safeParse, falling back to `fallback` with a warning. Lists registered in LISTS keep
 * their valid items.
 */
function lenient(schema: v.GenericSchema, input: unknown, fallback: unknown, path: string, warn: Warnings): unknown {
  if (isObjectSchema(schema)) {
    const defaults = isRecord(fallback) ? fallback : {};
    if (!isRecord(input)) {
      warn.add(`${path}: must be an object, got ${preview(input)}; using the defaults`);
      return plainCopy(defaults);
    }
    const out: Record<string, unknown> = {};
    for (const key of Object.keys(schema.entries)) {
      const entry = schema.entries[key];
      if (Object.hasOwn(input, key) && input[key] !== undefined) {
        out[key] = lenient(entry, input[key], defaults[key], `${path}.${key}`, warn);
      } else if (defaults[key] !== undefined) {
        out[key] = plainCopy(defaults[key]);
      }
    }
    for (const key of Object.keys(input)) {
      if (!Object.hasOwn(schema.entries, key)) warn.add(`${path}.${keyName(key)}: unknown setting, ignored`);
    }
    return out;
  }
  const parsed = v.safeParse(schema, input);
  if (parsed.success) return parsed.output;
  const asList = LISTS.get(schema);
  if (asList && Array.isArray(input)) {
    const kept: unknown[] = [];
    let bad = 0;
    for (const item of input) {
      if (kept.length >= asList.max) break;
      const r = v.safeParse(asList.item, item);
      if (r.success) kept.push(r.output); else bad++;
    }
    const extra = input.length - kept.length - bad;
    if (bad) warn.add(`${path}: dropped ${bad} invalid ${bad === 1 ? 'entry' : 'entries'} (${firstMessage(parsed.issues)})`);
    if (extra > 0) warn.add(`${path}: kept the first ${asList.max} entries, dropped ${extra}`);
    return kept;
  }
  warn.add(`${path}: ${firstMessage(parsed.issues)}, got ${preview(input)}; using the default${showDefault(fallback)}`);
  return plainCopy(fallback);
}

/**
 * Validate an all-or-nothing part (source, camera, education): its output, or undefined with a warning that ends
 * with `instead` (what happens then).
 */
function whole<T>(schema: v.GenericSchema<unknown, T>, input: unknown, path: string, warn: Warnings, instead: string): T | undefined {
  const parsed = v.safeParse(schema, input);
  if (!parsed.success) {
    const issue = parsed.issues[0];
    const where = issue ? v.getDotPath(issue) : null;
    warn.add(`${path}${where ? `.${keyName(where)}` : ''}: ${firstMessage(parsed.issues)}; ${instead}`);
    return undefined;
  }
  if (isRecord(input) && isRecord(parsed.output)) {
    for (const key of Object.keys(input)) {
      if (!Object.hasOwn(parsed.output, key)) warn.add(`${path}.${keyName(key)}: unknown setting, ignored`);
    }
  }
  return parsed.output;
}

const TOP_KEYS = new Set(['v', 'source', 'params', 'display', 'camera', 'education']);

/**
 * A complete, valid LinkState from untrusted input (a schema-2 object, after migration): valid keys are kept,
 * invalid ones take their default, unknown ones are dropped; each case is one warning. Never throws.
 */
export function validateLinkState(input: unknown, options: ValidateOptions = {}): Validated {
  const warn = new Warnings();
  const state = defaultLinkState();
  try {
    if (!isRecord(input)) {
      warn.add(`the state must be an object, got ${preview(input)}; using the defaults`);
      return { state, warnings: warn.done() };
    }
    if (input.v !== LINK_SCHEMA_VERSION) warn.add(`v: expected ${LINK_SCHEMA_VERSION}, got ${preview(input.v)}`);
    for (const key of Object.keys(input)) if (!TOP_KEYS.has(key)) warn.add(`${keyName(key)}: unknown setting, ignored`);

    if (Object.hasOwn(input, 'source')) {
      const source = whole(SourceSchema, input.source, 'source', warn, `opening the sample "${DEFAULT_SAMPLE}" instead`);
      if (source && source.kind === 'sample' && options.knownSamples && !options.knownSamples.includes(source.id)) {
        warn.add(`source: there is no sample "${keyName(source.id)}"; opening the sample "${DEFAULT_SAMPLE}" instead`);
      } else if (source) state.source = source;
    } else {
      warn.add(`source: missing; opening the sample "${DEFAULT_SAMPLE}"`);
    }
    if (Object.hasOwn(input, 'params')) state.params = lenient(ParamsSchema, input.params, state.params, 'params', warn) as LinkParams;
    if (Object.hasOwn(input, 'display')) state.display = lenient(DisplaySchema, input.display, state.display, 'display', warn) as LinkDisplay;
    if (Object.hasOwn(input, 'camera') && input.camera !== undefined) {
      const camera = whole(CameraSchema, input.camera, 'camera', warn, 'keeping the current view');
      if (camera) state.camera = camera.fov === undefined ? { position: camera.position, target: camera.target } : camera;
    }
    if (Object.hasOwn(input, 'education') && input.education !== undefined) {
      const education = whole(EducationSchema, input.education, 'education', warn, 'education mode stays off');
      if (education) state.education = education;
    }
    return { state, warnings: warn.done() };
  } catch (error) {
    // Not expected (the walk only parses); a bug here must still not break opening the app.
    warn.add(`the state could not be read (${error instanceof Error ? error.message : String(error)}); using the defaults`);
    return { state: defaultLinkState(), warnings: warn.done() };
  }
}
