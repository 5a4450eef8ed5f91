// The groom parameters on the JavaScript side, derived from the core's parameter table (wasm/include/hairtubes/
// params.h, served by Pipeline.schema()): the spec type, defaults, the stage of a key, and the same strict
// patch validation the core applies, so the app can refuse a bad patch before it reaches a worker and keep its
// state exactly as it was. Everything here takes the schema as a value; web/core/coreSchema.ts holds the app's.

// --- the values (the params JSON; all keys optional in a patch, full here) ---------------------------------------

export type RampKeys = Array<[number, number]>;
export interface RampParams {
  keys: RampKeys;
  interp: 'linear' | 'smooth';
}

export interface ClumpParams { count: number; strength: number; profile: RampParams }
/** "Scraggle": periodic noise along the strand. */
export interface FrizzParams { amplitude: number; frequency: number; profile: RampParams }
export interface StrayParams { percent: number; distribution: RampParams; amount: number; noise: number; length: number }
export interface FractureParams {
  enabled: boolean;
  cells: number;
  tubeCells: Array<[number, number]>;
  seed: number;
  sites: Array<[number, number]>;
  section: number;
  separation: number;
  taper: number;
}

/**
 * The TypeScript shape of the params object. The keys, ranges, defaults and descriptions live in the core's
 * table; tests/unit/params-schema.test.ts fails when this type and the table disagree.
 */
export interface GroomParams {
  lambda: number;
  field: 'auto' | 'harmonic' | 'fiedler';
  nev: number;
  isolines: number | 'auto';
  spacing: 'arclength' | 'isovalue';
  pointsPerRing: number;
  denseValues: number;
  maxTurnDegrees: number;
  hairsPerTube: number;
  smoothing: { iterations: number; strength: number };
  project: boolean;
  density: RampParams;
  jitter: number;
  seed: number;
  upsample: number;
  rootWidth: number;
  taper: RampParams;
  clump: ClumpParams;
  frizz: FrizzParams;
  strays: StrayParams;
  fracture: FractureParams;
  geodesic: boolean;
  flipAll: boolean;
  flip: number[];
  /** Checked before anything big is allocated: strand memory in GB, vertices per tube. */
  limits: { strandMemory: number; tubeVertices: number };
}

/** Deep-partial: what setParams accepts (nested objects merge key by key, like the core). */
export type GroomParamsPatch = { [K in keyof GroomParams]?: GroomParams[K] extends Array<unknown> ? GroomParams[K]
  : GroomParams[K] extends object ? { [S in keyof GroomParams[K]]?: GroomParams[K][S] } : GroomParams[K] };

// --- the schema ------------------------------------------------------------------------------------------------------

export type ParamType = 'number' | 'integer' | 'integerOrAuto' | 'boolean' | 'enum' | 'ramp' | 'tubeIds' | 'tubeCells' | 'sites';
/** The stage whose cache a change invalidates (and everything downstream). */
export type ParamStage = 'operators' | 'field' | 'rings' | 'orientation' | 'strands' | 'fracture' | 'style' | 'debug' | 'limits';

export interface ParamSpec {
  /** Key path: "lambda", "frizz.amplitude". */
  key: string;
  type: ParamType;
  default: unknown;
  /** number, integer, integerOrAuto; tubeCells: the cells per entry. */
  min?: number;
  max?: number;
  options?: string[];
  maxItems?: number;
  /** ramp: some key's y must be above 0 (a density of zeros places no hair). */
  nonZero?: boolean;
  stage: ParamStage;
  description: string;
}

export interface ParamSchema {
  readonly params: readonly ParamSpec[];
  readonly byKey: ReadonlyMap<string, ParamSpec>;
}

const TYPES: readonly ParamType[] = ['number', 'integer', 'integerOrAuto', 'boolean', 'enum', 'ramp', 'tubeIds', 'tubeCells', 'sites'];
const STAGES: readonly ParamStage[] = ['operators', 'field', 'rings', 'orientation', 'strands', 'fracture', 'style', 'debug', 'limits'];
export const MAX_TUBE_ID = 2 ** 30;

/** Parse Pipeline.schema()'s record (a string or its JSON value); throws on anything malformed. */
export function parseSchema(input: unknown): ParamSchema {
  const doc: unknown = typeof input === 'string' ? JSON.parse(input) : input;
  const list = (doc as { params?: unknown } | null)?.params;
  if (!Array.isArray(list) || list.length === 0) throw new Error('parameter schema: expected {"params": [...]}');
  const params: ParamSpec[] = list.map((raw: unknown, i) => {
    const s = raw as Partial<ParamSpec>;
    if (typeof s.key !== 'string' || !/^[A-Za-z]+(\.[A-Za-z]+)?$/.test(s.key)) throw new Error(`parameter schema: entry ${i} has no valid key`);
    if (!TYPES.includes(s.type as ParamType)) throw new Error(`parameter schema: ${s.key} has an unknown type`);
    if (!STAGES.includes(s.stage as ParamStage)) throw new Error(`parameter schema: ${s.key} has an unknown stage`);
    return { key: s.key, type: s.type as ParamType, default: s.default, min: s.min, max: s.max, options: s.options, maxItems: s.maxItems, ...(s.nonZero === true ? { nonZero: true } : {}), stage: s.stage as ParamStage, description: String(s.description ?? '') };
  });
  return { params, byKey: new Map(params.map((p) => [p.key, p])) };
}

export function paramSpec(schema: ParamSchema, key: string): ParamSpec {
  const spec = schema.byKey.get(key);
  if (!spec) throw new Error(`no parameter "${key}" in the core's schema`);
  return spec;
}

/** The core's defaults as a full params object. */
export function schemaDefaults(schema: ParamSchema): GroomParams {
  const out: Record<string, unknown> = {};
  for (const spec of schema.params) setPath(out, spec.key, clone(spec.default));
  return out as unknown as GroomParams;
}

/**
 * Strand and fracture keys whose change makes new strands but keeps every set's strand and point counts, the
 * layout of the hair on screen: such a groom can be previewed too, each shown strand's t summed again from its
 * description (docs/method.md §12d). Not hairsPerTube or upsample (other counts), not the toggles and counts of
 * fracture (other pieces), not the stages before (slow, regroomed on release), and not smoothing: its projection
 * back onto the mesh makes the strands most of the groom, so its preview came just before the exact hair (a mesh
 * of irregular fixtures at 4000 hairs: 880 against 1,275 ms) and delayed it.
 */
export const LAYOUT_KEEPING_KEYS: ReadonlySet<string> = new Set([
  'density', 'jitter', 'seed', 'fracture.separation', 'fracture.taper',
]);

/**
 * What a groom of `to` changes in the hair groomed with `from`, when it can be shown from descriptions first
 * (docs/method.md §12d): 'restyle', style-stage keys only (clump, frizz, strays: the same strands, restyled);
 * 'strands', some LAYOUT_KEEPING_KEYS too (new strands, the same layout); null, anything else.
 */
export function previewableChange(schema: ParamSchema, from: GroomParams, to: GroomParams): 'restyle' | 'strands' | null {
  let kind: 'restyle' | 'strands' = 'restyle';
  for (const spec of schema.params) {
    if (spec.stage === 'style') continue;
    const a = getPath(from as unknown as Record<string, unknown>, spec.key);
    const b = getPath(to as unknown as Record<string, unknown>, spec.key);
    if (a === b || JSON.stringify(a) === JSON.stringify(b)) continue;
    if (!LAYOUT_KEEPING_KEYS.has(spec.key)) return null;
    kind = 'strands';
  }
  return kind;
}

/** Stages whose change re-runs the parameterization (an eigen solve or ring tracing): regroom on release. */
export function isSlowStage(stage: ParamStage): boolean {
  return stage === 'operators' || stage === 'field' || stage === 'rings';
}

// --- validation, with the core's messages ---------------------------------------------------------------------------

const num = (x: number): string => JSON.stringify(x);
const isNumber = (v: unknown): v is number => typeof v === 'number' && Number.isFinite(v);

function checkInteger(v: unknown, lo: number, hi: number): string | null {
  if (typeof v !== 'number') return 'expected an integer';
  if (!Number.isInteger(v) || v < lo || v > hi) return `must be an integer from ${num(lo)} to ${num(hi)}`;
  return null;
}

function checkRamp(v: unknown, key: string, nonZero = false): { key: string; why: string } | null {
  if (!isPlainObject(v)) return { key, why: 'expected {"keys": [[x, y], ...], "interp": "linear"|"smooth"}' };
  for (const [k, value] of Object.entries(v)) {
    if (k === 'keys') {
      if (!Array.isArray(value) || value.length < 1 || value.length > 64) return { key: `${key}.keys`, why: 'expected 1 to 64 [x, y] pairs' };
      for (const pair of value) {
        if (!Array.isArray(pair) || pair.length !== 2 || typeof pair[0] !== 'number' || typeof pair[1] !== 'number') return { key: `${key}.keys`, why: 'each key is [x, y] with numbers' };
        const [x, y] = pair as [number, number];
        if (!isNumber(x) || !isNumber(y) || x < 0 || x > 1 || y < 0 || y > 1e6) return { key: `${key}.keys`, why: 'x must be in [0, 1] and y in [0, 1e6]' };
      }
      if (nonZero && !value.some((pair) => (pair as [number, number])[1] > 0)) return { key: `${key}.keys`, why: 'are zero everywhere: some y must be above 0' };
    } else if (k === 'interp') {
      if (value !== 'linear' && value !== 'smooth') return { key: `${key}.interp`, why: 'expected "linear" or "smooth"' };
    } else {
      return { key: `${key}.${k}`, why: 'unknown key' };
    }
  }
  return null;
}

/** Why `value` is not valid for `spec` (as `{key, why}`, key possibly deeper), or null. */
export function checkParamValue(spec: ParamSpec, value: unknown): { key: string; why: string } | null {
  const fail = (why: string | null, key = spec.key) => (why === null ? null : { key, why });
  const lo = spec.min ?? 0, hi = spec.max ?? 0;
  switch (spec.type) {
    case 'number':
      if (typeof value !== 'number') return fail('expected a number');
      return fail(!Number.isFinite(value) || value < lo || value > hi ? `must be between ${num(lo)} and ${num(hi)}` : null);
    case 'integer': return fail(checkInteger(value, lo, hi));
    case 'integerOrAuto':
      if (value === 'auto') return null;
      if (typeof value !== 'number') return fail('expected "auto" or an integer');
      return fail(checkInteger(value, lo, hi));
    case 'boolean': return fail(typeof value === 'boolean' ? null : 'expected true or false');
    case 'enum': {
      const options = spec.options ?? [];
      if (typeof value === 'string' && options.includes(value)) return null;
      const quoted = options.map((o) => `"${o}"`);
      return fail(`expected ${quoted.length > 1 ? `${quoted.slice(0, -1).join(', ')} or ${quoted[quoted.length - 1]}` : quoted[0]}`);
    }
    case 'ramp': return checkRamp(value, spec.key, spec.nonZero === true);
    case 'tubeIds':
    case 'tubeCells':
    case 'sites': {
      const what = spec.type === 'tubeIds' ? 'tube ids' : spec.type === 'tubeCells' ? '[tube id, cells] entries' : '[x, y] sites';
      const max = spec.maxItems ?? 0;
      if (!Array.isArray(value) || value.length > max) return fail(`expected a list of at most ${max} ${what}`);
      for (let i = 0; i < value.length; i++) {
        const at = `${spec.key}[${i}]`;
        const item: unknown = value[i];
        if (spec.type === 'tubeIds') {
          const why = checkInteger(item, 0, MAX_TUBE_ID);
          if (why) return fail(why, at);
        } else if (spec.type === 'tubeCells') {
          if (!Array.isArray(item) || item.length !== 2) return fail('each entry is [tube id, cells]', at);
          const why0 = checkInteger(item[0], 0, MAX_TUBE_ID);
          if (why0) return fail(why0, `${at}[0]`);
          const why1 = checkInteger(item[1], lo, hi);
          if (why1) return fail(why1, `${at}[1]`);
        } else {
          if (!Array.isArray(item) || item.length !== 2 || typeof item[0] !== 'number' || typeof item[1] !== 'number') return fail('each site is [x, y] with numbers', at);
          const [x, y] = item as [number, number];
          if (!isNumber(x) || !isNumber(y) || x * x + y * y > 1 + 1e-9) return fail('sites lie in the unit disc (x² + y² ≤ 1)', at);
        }
      }
      return null;
    }
  }
}

/** The deepest nesting of arrays and objects a params document may have: the core's kMaxParamsDepth (params.h). */
export const MAX_PARAMS_DEPTH = 64;
/** The core's message for a deeper document. */
export const PARAMS_TOO_DEEP = `parameters nest deeper than ${MAX_PARAMS_DEPTH} levels of arrays and objects`;

/**
 * Whether `value` nests arrays and objects more than `limit` deep. Iterative, so a 10,000-deep document is
 * measured without overflowing the stack (everything recursive runs after this check).
 */
export function nestsDeeperThan(value: unknown, limit: number = MAX_PARAMS_DEPTH): boolean {
  const stack: Array<[unknown, number]> = [[value, 0]];
  while (stack.length > 0) {
    const [v, depth] = stack.pop()!;
    if (typeof v !== 'object' || v === null) continue;
    if (depth + 1 > limit) return true;
    for (const child of Array.isArray(v) ? v : Object.values(v)) stack.push([child, depth + 1]);
  }
  return false;
}

export type PatchResult =
  | { ok: true; params: GroomParams; keys: string[] }
  | { ok: false; message: string };

/**
 * `patch` over `current`, as the core's parseParams does it: nested objects (smoothing, clump, frizz, strays,
 * fracture) merge key by key, a ramp's keys and interp separately; unknown keys and out-of-range values are
 * refused with a message naming the key path. `current` is never modified; `keys` lists the leaf paths set.
 */
export function applyParamsPatch(schema: ParamSchema, current: GroomParams, patch: unknown): PatchResult {
  const bad = (key: string, why: string): PatchResult => ({ ok: false, message: `parameter "${key}": ${why}` });
  if (!isPlainObject(patch)) return { ok: false, message: 'parameters must be an object' };
  if (nestsDeeperThan(patch)) return { ok: false, message: PARAMS_TOO_DEEP };
  const next = clone(current) as unknown as Record<string, unknown>;
  const keys: string[] = [];
  const applyLeaf = (spec: ParamSpec, value: unknown): PatchResult | null => {
    const problem = checkParamValue(spec, value);
    if (problem) return bad(problem.key, problem.why);
    const merged = spec.type === 'ramp' ? { ...(getPath(next, spec.key) as object), ...clone(value as object) } : clone(value);
    if (spec.type === 'tubeCells') setPath(next, spec.key, normalizeTubeCells(merged as Array<[number, number]>));
    else if (spec.type === 'tubeIds') setPath(next, spec.key, [...new Set(merged as number[])].sort((a, b) => a - b));
    else setPath(next, spec.key, merged);
    keys.push(spec.key);
    return null;
  };
  for (const [key, value] of Object.entries(patch)) {
    if (value === undefined) continue;
    const leaf = schema.byKey.get(key);
    if (leaf) {
      const failed = applyLeaf(leaf, value);
      if (failed) return failed;
      continue;
    }
    if (!schema.params.some((s) => s.key.startsWith(`${key}.`))) return bad(key, 'unknown parameter');
    if (!isPlainObject(value)) return bad(key, 'expected an object');
    for (const [sub, subValue] of Object.entries(value)) {
      if (subValue === undefined) continue;
      const spec = schema.byKey.get(`${key}.${sub}`);
      if (!spec) return bad(`${key}.${sub}`, 'unknown key');
      const failed = applyLeaf(spec, subValue);
      if (failed) return failed;
    }
  }
  return { ok: true, params: next as unknown as GroomParams, keys };
}

/** The first failure of a full params object against the schema, or null (e.g. a restored autosave). */
export function validateParams(schema: ParamSchema, params: GroomParams): string | null {
  for (const spec of schema.params) {
    const problem = checkParamValue(spec, getPath(params as unknown as Record<string, unknown>, spec.key));
    if (problem) return `parameter "${problem.key}": ${problem.why}`;
  }
  return null;
}

// --- helpers ----------------------------------------------------------------------------------------------------------

/** Sorted by tube id, a repeated id keeping its last count: as the core keeps them. */
function normalizeTubeCells(entries: ReadonlyArray<[number, number]>): Array<[number, number]> {
  const byId = new Map<number, number>();
  for (const [id, k] of entries) byId.set(id, k);
  return [...byId.entries()].sort((a, b) => a[0] - b[0]);
}

function isPlainObject(v: unknown): v is Record<string, unknown> {
  return typeof v === 'object' && v !== null && !Array.isArray(v) && (Object.getPrototypeOf(v) === Object.prototype || Object.getPrototypeOf(v) === null);
}

function clone<T>(v: T): T {
  return v === undefined ? v : JSON.parse(JSON.stringify(v)) as T;
}

export function getPath(obj: Record<string, unknown>, key: string): unknown {
  const [head, tail] = key.split('.');
  const value = obj[head];
  return tail === undefined ? value : (value as Record<string, unknown> | undefined)?.[tail];
}

function setPath(obj: Record<string, unknown>, key: string, value: unknown): void {
  const [head, tail] = key.split('.');
  if (tail === undefined) { obj[head] = value; return; }
  const group = (obj[head] ??= {}) as Record<string, unknown>;
  group[tail] = value;
}
