// The schema-2 style link: round trips, the v1 migration, versions, limits, and untrusted input (fuzzed) that
// must never throw, never pollute a prototype, never reach the page as markup, and always yield a valid state or a
// message.
import { readdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { deflateSync } from 'fflate';
import * as v from 'valibot';
import { describe, expect, it } from 'vitest';
import { encodeGroom } from './support/v1Link';
import {
  decodeFragment, encodeFragment, fromBase64Url, hasLinkState, inflateCapped, MAX_FRAGMENT_CHARS, MIGRATIONS, toBase64Url,
  type DecodeResult,
} from '../../web/app/link/linkCodec';
import {
  defaultLinkState, LINK_SCHEMA_VERSION, LinkStateSchema, validateLinkState, type LinkState,
} from '../../web/app/link/linkSchema';
import { DEFAULT_SAMPLE } from '../../web/app/shell/samples';

// --- helpers ------------------------------------------------------------------------------------------------------

/** mulberry32: a small seeded PRNG, so a failing fuzz case can be replayed. */
function rng(seed: number): () => number {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

const utf8 = (text: string): Uint8Array => new TextEncoder().encode(text);
/** A schema-2 fragment around arbitrary JSON text (the codec's envelope without its validation). */
const rawFragment = (json: string, zip = false): string =>
  `#s=2.${zip ? 'z' : 'j'}.${toBase64Url(zip ? deflateSync(utf8(json), { level: 9 }) : utf8(json))}`;

function richState(): LinkState {
  const state = defaultLinkState();
  state.source = { kind: 'file', name: 'mesh.obj', bytes: 123456, sha256: 'ab'.repeat(32) };
  state.params.hairsPerTube = 4000;
  state.params.isolines = 'auto';
  state.params.field = 'fiedler';
  state.params.seed = 2 ** 53 - 1;
  state.params.flip = [0, 3, 17];
  state.params.density = { keys: [[0, 0.2], [0.5, 1], [1, 0.4]], interp: 'smooth' };
  state.params.clump = { count: 12, strength: 0.8, profile: { keys: [[0, 0], [1, 1]], interp: 'linear' } };
  state.params.frizz = { amplitude: 0.3, frequency: 12, profile: { keys: [[0, 0.1], [1, 1]], interp: 'smooth' } };
  state.params.strays = { percent: 4, distribution: { keys: [[0, 0], [1, 1]], interp: 'linear' }, amount: 2, noise: 0.5, length: -0.5 };
  state.params.fracture = {
    enabled: true, cells: 7, tubeCells: [[0, 3], [5, 256]], seed: 42, sites: [[0.5, -0.5], [0, 0], [-1, 0]],
    section: 0.25, separation: 0.5, taper: 0.1,
  };
  state.display = { ...state.display, mode: 'fast', percent: 35, rootColor: '#102030', colorSource: 'texture', isolines: true };
  state.camera = { position: [1.5, -2, 3.25], target: [0, 0.5, 0], fov: 40 };
  state.education = { step: 'fig3' };
  return state;
}

/** Every object and array in `x` is a plain one (no prototype swapped in through __proto__). */
function plainData(x: unknown, depth = 0): boolean {
  if (depth > 20) return false;
  if (x === null || typeof x === 'string' || typeof x === 'boolean') return true;
  if (typeof x === 'number') return Number.isFinite(x);
  if (Array.isArray(x)) return Object.getPrototypeOf(x) === Array.prototype && x.every((e) => plainData(e, depth + 1));
  if (typeof x === 'object') {
    return Object.getPrototypeOf(x) === Object.prototype && !Object.hasOwn(x, '__proto__')
      && Object.values(x).every((e) => plainData(e, depth + 1));
  }
  return false;
}

/** What every decode must give: a valid, plain state, or a clear message. */
function expectSane(result: DecodeResult): void {
  if (result.ok) {
    const strict = v.safeParse(LinkStateSchema, result.state);
    expect(strict.success, JSON.stringify(strict.issues?.[0]?.message)).toBe(true);
    expect(plainData(result.state)).toBe(true);
    expect(result.warnings.every((w) => typeof w === 'string' && w.length <= 300)).toBe(true);
    expect(result.warnings.length).toBeLessThanOrEqual(41);
  } else {
    expect(result.message).toMatch(/^this link (is damaged|was made by a newer hairtubes|holds no hairtubes)/);
    expect(result.message.length).toBeLessThan(400);
  }
}

const prototypeSnapshot = (): string[] => Object.getOwnPropertyNames(Object.prototype).sort();

// --- round trips --------------------------------------------------------------------------------------------------

describe('link codec: round trips', () => {
  it('a small state, uncompressed', () => {
    const state = defaultLinkState();
    const fragment = encodeFragment(state, Infinity);
    expect(fragment.startsWith('#s=2.j.')).toBe(true);
    const back = decodeFragment(fragment);
    expect(back).toEqual({ ok: true, state, warnings: [], version: 2 });
  });

  it('the default state is compressed (over 200 characters of JSON)', () => {
    const fragment = encodeFragment(defaultLinkState());
    expect(fragment.startsWith('#s=2.z.')).toBe(true);
    expect(fragment.length).toBeLessThan(JSON.stringify(defaultLinkState()).length);
    expect(decodeFragment(fragment)).toMatchObject({ ok: true, state: defaultLinkState(), warnings: [] });
  });

  it('a state with every part set (file source, ramps, style, fracture, camera, education)', () => {
    const state = richState();
    const back = decodeFragment(encodeFragment(state));
    expect(back.ok && back.warnings).toEqual([]);
    expect(back.ok && back.state).toEqual(state);
  });

  it('a large state (4096 fracture overrides, 256 sites, many flips) through deflate', () => {
    const random = rng(7);
    const state = richState();
    state.params.flip = Array.from({ length: 2000 }, (_, i) => i * 3);
    state.params.fracture.tubeCells = Array.from({ length: 4096 }, (_, i) => [i, 1 + (i % 256)] as [number, number]);
    state.params.fracture.sites = Array.from({ length: 256 }, () => {
      const r = Math.sqrt(random()), a = random() * 2 * Math.PI;
      return [r * Math.cos(a) * 0.999, r * Math.sin(a) * 0.999] as [number, number];
    });
    state.source = { kind: 'url', url: 'https://example.com/grooms/big%20mesh.obj?x=1' };
    const fragment = encodeFragment(state);
    expect(fragment.startsWith('#s=2.z.')).toBe(true);
    expect(fragment.length).toBeLessThan(MAX_FRAGMENT_CHARS);
    const back = decodeFragment(fragment);
    expect(back.ok && back.warnings).toEqual([]);
    expect(back.ok && back.state).toEqual(state);
  });

  it('is canonical: the same state gives the same fragment, whatever the key order', () => {
    const state = richState();
    const reordered = JSON.parse(JSON.stringify({ education: state.education, camera: state.camera, display: state.display, params: state.params, source: state.source, v: 2 })) as LinkState;
    expect(encodeFragment(reordered)).toBe(encodeFragment(state));
    const back = decodeFragment(encodeFragment(state));
    expect(back.ok && encodeFragment(back.state)).toBe(encodeFragment(state));
  });

  it('finds the state among other fragment parts', () => {
    const fragment = encodeFragment(richState());
    expect(decodeFragment(`#debug=1&${fragment.slice(1)}&x`)).toMatchObject({ ok: true, state: richState() });
    expect(decodeFragment(fragment.slice(1))).toMatchObject({ ok: true });
    expect(hasLinkState('#a=1')).toBe(false);
    expect(hasLinkState(fragment)).toBe(true);
  });

  it('base64url round-trips every length', () => {
    const random = rng(3);
    for (let n = 0; n < 70; n++) {
      const bytes = Uint8Array.from({ length: n }, () => Math.floor(random() * 256));
      const text = toBase64Url(bytes);
      expect(text).toBe(Buffer.from(bytes).toString('base64url'));
      expect(fromBase64Url(text)).toEqual(bytes);
    }
    expect(fromBase64Url('ab=c')).toBeNull();
    expect(fromBase64Url('abcde')).toBeNull();
    expect(fromBase64Url('ab+/')).toBeNull();
  });
});

// --- versions -------------------------------------------------------------------------------------------------

describe('link codec: versions', () => {
  it('migrates a v1 link (#g=) made by the current app', () => {
    const old = encodeGroom({ v: 1, params: { hairsPerTube: 123, flip: [2], density: { keys: [[0, 0.5], [1, 1]], interp: 'smooth' } }, display: { percent: 40 }, sample: 'braid' });
    const result = decodeFragment(`#g=${old}`);
    expect(result.ok).toBe(true);
    if (!result.ok) return;
    expect(result.version).toBe(1);
    expect(result.warnings).toEqual([]);
    expect(result.state.source).toEqual({ kind: 'sample', id: 'braid' });
    expect(result.state.params.hairsPerTube).toBe(123);
    expect(result.state.params.flip).toEqual([2]);
    expect(result.state.params.density).toEqual({ keys: [[0, 0.5], [1, 1]], interp: 'smooth' });
    expect(result.state.params.clump).toEqual(defaultLinkState().params.clump);
    expect(result.state.display.percent).toBe(40);
    expect(result.state.display.colorSource).toBe('gradient');
    expect(result.state.camera).toBeUndefined();
  });

  it('migrates a v1 link without a sample (a dropped file) to the default sample, with a warning', () => {
    const result = decodeFragment(`#g=${encodeGroom({ v: 1, params: { seed: 9 } })}`);
    expect(result.ok && result.state.source).toEqual({ kind: 'sample', id: DEFAULT_SAMPLE });
    expect(result.ok && result.warnings.join(' ')).toMatch(/names no mesh/);
  });

  it('keeps what is valid in a damaged v1 link', () => {
    const json = '{"v":1,"params":{"hairsPerTube":"many","jitter":0.25,"bogus":true},"display":{"mode":"wild","width":2},"sample":"one_lock"}';
    const result = decodeFragment(`#g=${toBase64Url(utf8(json))}`);
    expect(result.ok).toBe(true);
    if (!result.ok) return;
    expect(result.state.params.jitter).toBe(0.25);
    expect(result.state.params.hairsPerTube).toBe(1000);
    expect(result.state.display.width).toBe(2);
    expect(result.state.display.mode).toBe('shaded');
    expect(result.warnings.join('\n')).toMatch(/params\.hairsPerTube.*\n.*params\.bogus.*\n.*display\.mode/s);
  });

  it('refuses a v1 payload that is not a v1 groom', () => {
    expect(decodeFragment(`#g=${toBase64Url(utf8('{"v":7}'))}`)).toMatchObject({ ok: false, reason: 'damaged' });
  });

  it('names a newer schema, from the prefix alone or from the payload', () => {
    const byPrefix = decodeFragment('#s=3.q.whatever-this-is');
    expect(byPrefix).toMatchObject({ ok: false, reason: 'newer' });
    expect(!byPrefix.ok && byPrefix.message).toMatch(/^this link was made by a newer hairtubes \(schema 3\)/);
    const byPayload = decodeFragment(rawFragment('{"v":3,"source":{}}'));
    expect(!byPayload.ok && byPayload.message).toMatch(/newer hairtubes \(schema 3\)/);
  });

  it('has a migration for every older schema', () => {
    for (let n = 1; n < LINK_SCHEMA_VERSION; n++) expect(typeof MIGRATIONS[n]).toBe('function');
  });
});

// --- damaged links ------------------------------------------------------------------------------------------------

describe('link codec: damaged links', () => {
  const fragment = encodeFragment(richState());

  it.each([
    ['no state', '', 'absent'],
    ['another fragment', '#section-2', 'absent'],
    ['no schema number', '#s=x.j.abc', 'damaged'],
    ['schema 1 in the new format', '#s=1.j.e30', 'damaged'],
    ['an unknown encoding', '#s=2.q.e30', 'damaged'],
    ['bad base64url', '#s=2.j.ab$c', 'damaged'],
    ['not JSON', `#s=2.j.${toBase64Url(utf8('{"v":2,'))}`, 'damaged'],
    ['not UTF-8', `#s=2.j.${toBase64Url(Uint8Array.of(0x7b, 0xff, 0x7d))}`, 'damaged'],
    ['a JSON array', rawFragment('[1,2]'), 'damaged'],
    ['mismatched versions', rawFragment('{"v":1}'), 'damaged'],
    ['a cut-short compressed link', fragment.slice(0, Math.floor(fragment.length * 0.6)), 'damaged'],
    ['an empty compressed payload', '#s=2.z.', 'damaged'],
  ])('%s', (_, hash, reason) => {
    const result = decodeFragment(hash);
    expect(result).toMatchObject({ ok: false, reason });
    expectSane(result);
  });

  it('refuses a fragment over 64 KB', () => {
    const result = decodeFragment(`#s=2.j.${'A'.repeat(MAX_FRAGMENT_CHARS)}`);
    expect(!result.ok && result.message).toMatch(/^this link is damaged: it is too long/);
  });

  it('stops a deflate bomb at 1 MB', () => {
    const bomb = deflateSync(new Uint8Array(30 * 1024 * 1024), { level: 9 });
    const hash = `#s=2.z.${toBase64Url(bomb)}`;
    expect(hash.length).toBeLessThan(MAX_FRAGMENT_CHARS);
    const started = performance.now();
    const result = decodeFragment(hash);
    expect(!result.ok && result.message).toBe('this link is damaged: its settings expand to more than 1 MB');
    expect(performance.now() - started).toBeLessThan(2000);
    expect(inflateCapped(bomb, 1024)).toEqual({ ok: false, why: 'too-big' });
  });

  it('survives deep nesting (300,000 levels of arrays, 50,000 of objects)', () => {
    const n = 300_000;
    const json = `{"v":2,"source":{"kind":"sample","id":"braid"},"params":{"flip":${'['.repeat(n)}${']'.repeat(n)}},"camera":${'{"a":'.repeat(50_000)}1${'}'.repeat(50_000)}}`;
    const result = decodeFragment(rawFragment(json, true));
    expectSane(result);
    expect(result.ok && result.warnings).toEqual([
      'params.flip: dropped 1 invalid entry (must be an integer from 0 to 1073741824)',
      'camera.position: must be {position: [x, y, z], target: [x, y, z], fov?}; keeping the current view',
    ]);
  });

  it('a JSON bomb just under the cap still decodes and is validated', () => {
    const json = `{"v":2,"source":{"kind":"sample","id":"braid"},"params":{"flip":[${new Array(400_000).fill(1).join(',')}]}}`;
    expect(json.length).toBeLessThan(1024 * 1024);
    const result = decodeFragment(rawFragment(json, true));
    expect(result.ok && result.state.params.flip.length).toBe(65536);
    expect(result.ok && result.warnings.join(' ')).toMatch(/params\.flip: kept the first 65536/);
  });
});

// --- validation -------------------------------------------------------------------------------------------------

describe('link validation', () => {
  it('keeps valid keys, defaults invalid ones per key, drops unknown ones — one warning each', () => {
    const { state, warnings } = validateLinkState(JSON.parse(`{
      "v": 2, "source": {"kind": "sample", "id": "braid", "extra": 1},
      "params": {"lambda": 200, "nev": 4, "isolines": "many", "smoothing": {"iterations": 3, "strength": 2},
                 "flip": [1, -2, "x", 4], "clump": {"count": 8, "profile": {"keys": [[0, 0], [2, 1]], "interp": "smooth"}},
                 "fracture": {"tubeCells": [[1, 2], [3, 0]], "sites": [[0.9, 0.9], [0.1, 0.2]], "seed": 1.5},
                 "typo": 1},
      "display": {"percent": 55, "rootColor": "red", "colorSource": "mesh"},
      "camera": {"position": [0, 1, 2], "target": [0, 0, 0], "fov": 500},
      "education": {"step": "b"}, "extra": {}
    }`));
    expect(state.source).toEqual({ kind: 'sample', id: 'braid' });
    expect(state.params.lambda).toBe(1.5);
    expect(state.params.nev).toBe(4);
    expect(state.params.isolines).toBe(32);
    expect(state.params.smoothing).toEqual({ iterations: 3, strength: 0.5 });
    expect(state.params.flip).toEqual([1, 4]);
    expect(state.params.clump.count).toBe(8);
    expect(state.params.clump.profile).toEqual({ keys: [[0, 0], [1, 1]], interp: 'smooth' });
    expect(state.params.fracture.tubeCells).toEqual([[1, 2]]);
    expect(state.params.fracture.sites).toEqual([[0.1, 0.2]]);
    expect(state.params.fracture.seed).toBe(1);
    expect(state.display.percent).toBe(55);
    expect(state.display.rootColor).toBe('#3b2314');
    expect(state.display.colorSource).toBe('mesh');
    expect(state.camera).toBeUndefined();
    expect(state.education).toEqual({ step: 'b' });
    const text = warnings.join('\n');
    for (const key of ['extra', 'source.extra', 'params.lambda', 'params.isolines', 'params.smoothing.strength', 'params.flip', 'params.clump.profile.keys',
      'params.fracture.tubeCells', 'params.fracture.sites', 'params.fracture.seed', 'params.typo', 'display.rootColor', 'camera.fov']) {
      expect(text).toContain(`${key}:`);
    }
    expect(warnings.find((w) => w.startsWith('params.lambda'))).toBe('params.lambda: must be a number from 0 to 100, got 200; using the default 1.5');
    expect(text).not.toMatch(/params\.nev|display\.percent|education/);
  });

  it('fills missing keys from the defaults without a warning', () => {
    const { state, warnings } = validateLinkState({ v: 2, source: { kind: 'sample', id: 'braid' }, params: { jitter: 0.1 } });
    expect(warnings).toEqual([]);
    expect(state.params).toEqual({ ...defaultLinkState().params, jitter: 0.1 });
    expect(state.display).toEqual(defaultLinkState().display);
  });

  it('checks mesh sources: https only, no credentials, length, file fingerprints', () => {
    const source = (s: unknown) => validateLinkState({ v: 2, source: s });
    expect(source({ kind: 'url', url: 'https://example.com/a.obj' }).state.source).toEqual({ kind: 'url', url: 'https://example.com/a.obj' });
    for (const url of ['http://example.com/a.obj', 'javascript:alert(1)', 'https://user:pw@example.com/a.obj', 'https://u@example.com/', `https://example.com/${'a'.repeat(2100)}`, 'not a url', 42]) {
      const r = source({ kind: 'url', url });
      expect(r.state.source).toEqual({ kind: 'sample', id: DEFAULT_SAMPLE });
      expect(r.warnings[0]).toMatch(/^source\.url: must be an https URL/);
    }
    expect(source({ kind: 'file', name: 'a.obj', bytes: 10, sha256: 'AB'.repeat(32) }).state.source).toEqual({ kind: 'file', name: 'a.obj', bytes: 10, sha256: 'ab'.repeat(32) });
    expect(source({ kind: 'file', name: 'a.obj', bytes: 10, sha256: 'xyz' }).warnings[0]).toMatch(/^source\.sha256: must be 64 hex digits/);
    expect(source({ kind: 'file', name: 'x'.repeat(256), bytes: 10, sha256: 'ab'.repeat(32) }).warnings[0]).toMatch(/^source\.name/);
    expect(source({ kind: 'sample', id: '../../etc' }).warnings[0]).toMatch(/^source\.id/);
    expect(source({ kind: 'ftp' }).warnings[0]).toMatch(/^source/);
    expect(validateLinkState({ v: 2, source: { kind: 'sample', id: 'nope' } }, { knownSamples: ['braid'] }).warnings[0]).toMatch(/no sample "nope"/);
  });

  it('never throws and gives the defaults for input that is not an object', () => {
    for (const input of [null, undefined, 3, 'x', [], [1], true, () => 1, Symbol('s'), 10n]) {
      const r = validateLinkState(input);
      expect(r.state).toEqual(defaultLinkState());
      expect(r.warnings.length).toBe(1);
    }
  });

  it('caps the number of warnings', () => {
    const params = Object.fromEntries(Array.from({ length: 500 }, (_, i) => [`k${i}`, i]));
    const r = validateLinkState({ v: 2, source: { kind: 'sample', id: 'a' }, params });
    expect(r.warnings.length).toBe(41);
    expect(r.warnings[40]).toBe('…and 460 more problems');
  });

  it('lets no __proto__ or constructor key through', () => {
    const before = prototypeSnapshot();
    const json = `{"v":2,"source":{"kind":"sample","id":"braid","__proto__":{"polluted":1}},"__proto__":{"polluted":1},
      "constructor":{"prototype":{"polluted":1}},
      "params":{"__proto__":{"polluted":1},"constructor":{"prototype":{"polluted":1}},"smoothing":{"__proto__":{"iterations":5}},
                "density":{"__proto__":[], "keys":[[0,1]],"interp":"linear"}},
      "display":{"__proto__":null},"camera":{"position":[0,0,1],"target":[0,0,0],"__proto__":{"fov":1}}}`;
    const result = decodeFragment(rawFragment(json, true));
    expectSane(result);
    expect(result.ok && result.state.params.smoothing.iterations).toBe(0);
    expect(result.ok && result.state.params.density.keys).toEqual([[0, 1]]);
    expect(result.ok && result.warnings.join(' ')).toMatch(/params\.__proto__: unknown setting/);
    expect(prototypeSnapshot()).toEqual(before);
    expect(({} as Record<string, unknown>).polluted).toBeUndefined();
  });
});

// --- fuzz ---------------------------------------------------------------------------------------------------

/** Markup a page would run if it ever wrote link text as HTML. */
const MARKUP = ['<img src=x onerror="globalThis.injected=1">', '"><script>globalThis.injected=1</script>'];

const KEYS = ['v', 'source', 'params', 'display', 'camera', 'education', 'kind', 'id', 'url', 'name', 'bytes', 'sha256',
  'lambda', 'flip', 'keys', 'interp', 'clump', 'fracture', 'tubeCells', 'sites', 'position', 'fov', 'step',
  '__proto__', 'constructor', 'prototype', 'toString', 'hasOwnProperty', '', 'x'.repeat(300), MARKUP[0], MARKUP[1]];

/** Random JSON text, deliberately nasty (wrong types, huge numbers, "NaN", long strings, deep nesting). */
function randomJson(random: () => number, depth = 0): string {
  const pick = <T>(xs: readonly T[]): T => xs[Math.floor(random() * xs.length)];
  const r = random();
  if (depth > 4 || r < 0.35) {
    return pick([
      () => String(Math.floor(random() * 2000) - 1000), () => String(random()), () => '1e308', () => '-1e308', () => '1e999',
      () => '9007199254740993', () => '-0', () => '"NaN"', () => '"Infinity"', () => 'null', () => 'true', () => 'false',
      () => JSON.stringify('s'.repeat(Math.floor(random() * 10))), () => JSON.stringify('long'.repeat(20000)),
      () => JSON.stringify(pick(['auto', 'smooth', 'linear', 'sample', 'url', 'file', 'https://example.com/x', 'fig3', '#ffffff', '\u0000\u202e', ...MARKUP])),
      () => `${'['.repeat(2000)}${']'.repeat(2000)}`,
    ])();
  }
  if (r < 0.6) {
    const n = Math.floor(random() * 5);
    return `[${Array.from({ length: n }, () => randomJson(random, depth + 1)).join(',')}]`;
  }
  const n = Math.floor(random() * 6);
  return `{${Array.from({ length: n }, () => `${JSON.stringify(pick(KEYS))}:${randomJson(random, depth + 1)}`).join(',')}}`;
}

/** Replace, delete or retype a few leaves of a valid state (JSON text, so __proto__ keys stay own keys). */
function mutatedStateJson(random: () => number): string {
  const state = richState() as unknown as Record<string, unknown>;
  const paths: string[][] = [];
  const walk = (x: unknown, path: string[]): void => {
    paths.push(path);
    if (x && typeof x === 'object') for (const [k, val] of Object.entries(x)) walk(val, [...path, k]);
  };
  walk(state, []);
  const marker = (i: number) => `"@@${i}@@"`;
  const replacements: string[] = [];
  const edits = 1 + Math.floor(random() * 4);
  for (let e = 0; e < edits; e++) {
    const path = paths[1 + Math.floor(random() * (paths.length - 1))];
    let parent: unknown = state;
    for (const k of path.slice(0, -1)) parent = parent && typeof parent === 'object' ? (parent as Record<string, unknown>)[k] : undefined;
    if (!parent || typeof parent !== 'object') continue;  // an ancestor was replaced by an earlier edit
    const last = path[path.length - 1];
    const into = parent as Record<string, unknown>;
    if (random() < 0.15) { delete into[last]; continue; }
    replacements.push(randomJson(random, 2));
    into[last] = `@@${replacements.length - 1}@@`;
  }
  const params = state.params;
  if (random() < 0.3 && params && typeof params === 'object') (params as Record<string, unknown>)['@@proto@@'] = 1;
  let text = JSON.stringify(state);
  replacements.forEach((json, i) => { text = text.replace(marker(i), json); });
  return text.replace('"@@proto@@"', '"__proto__"');
}

describe('link codec: fuzzed input never throws', () => {
  const valid = encodeFragment(richState());

  it('1,000 random fragments (random text, random bytes as payloads, random JSON)', () => {
    const random = rng(1);
    const before = prototypeSnapshot();
    const alphabet = 'ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_=.&#%+/ sgzj';
    for (let i = 0; i < 1000; i++) {
      let hash: string;
      const kind = i % 5;
      if (kind === 0) hash = '#' + Array.from({ length: Math.floor(random() * 200) }, () => alphabet[Math.floor(random() * alphabet.length)]).join('');
      else if (kind === 1) hash = `#s=2.${random() < 0.5 ? 'z' : 'j'}.${toBase64Url(Uint8Array.from({ length: Math.floor(random() * 300) }, () => Math.floor(random() * 256)))}`;
      else if (kind === 2) hash = `#g=${toBase64Url(Uint8Array.from({ length: Math.floor(random() * 300) }, () => Math.floor(random() * 256)))}`;
      else if (kind === 3) hash = rawFragment(randomJson(random), random() < 0.5);
      else hash = rawFragment(`{"v":2,"source":${randomJson(random)},"params":${randomJson(random)},"display":${randomJson(random)},"camera":${randomJson(random)},"education":${randomJson(random)}}`, random() < 0.5);
      let result: DecodeResult | undefined;
      expect(() => { result = decodeFragment(hash); }, `case ${i}`).not.toThrow();
      expectSane(result!);
    }
    expect(prototypeSnapshot()).toEqual(before);
    expect(({} as Record<string, unknown>).polluted).toBeUndefined();
  });

  it('10,000 mutated links (bit flips, truncations, character swaps in the payload; mutated state values)', () => {
    const random = rng(2);
    const before = prototypeSnapshot();
    const b64 = 'ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_';
    let opened = 0, refused = 0, warned = 0;
    for (let i = 0; i < 10000; i++) {
      let hash: string;
      const kind = i % 4;
      if (kind === 0) {
        // Flip 1–3 bits of the decoded payload, re-encode.
        const bytes = fromBase64Url(valid.slice('#s=2.z.'.length))!;
        for (let f = 0; f < 1 + Math.floor(random() * 3); f++) bytes[Math.floor(random() * bytes.length)] ^= 1 << Math.floor(random() * 8);
        hash = `#s=2.z.${toBase64Url(bytes)}`;
      } else if (kind === 1) {
        hash = valid.slice(0, Math.floor(random() * valid.length));
      } else if (kind === 2) {
        const chars = [...valid];
        for (let s = 0; s < 1 + Math.floor(random() * 4); s++) chars[7 + Math.floor(random() * (chars.length - 7))] = b64[Math.floor(random() * 64)];
        hash = chars.join('');
      } else {
        hash = rawFragment(mutatedStateJson(random), random() < 0.7);
      }
      let result: DecodeResult | undefined;
      expect(() => { result = decodeFragment(hash); }, `case ${i}`).not.toThrow();
      expectSane(result!);
      if (result!.ok) { opened++; if (result!.warnings.length) warned++; } else refused++;
      // A mutated state still opens, unless the edit hit `v` or made the link too long for the limit.
      if (kind === 3 && !result!.ok) expect(result!.message, `case ${i}`).toMatch(/too long|says schema|newer hairtubes/);
    }
    expect(prototypeSnapshot()).toEqual(before);
    expect((globalThis as { injected?: unknown }).injected).toBeUndefined();
    // Both outcomes occur: the fuzz reaches the validator, not only the envelope checks.
    expect(opened).toBeGreaterThan(2000);
    expect(refused).toBeGreaterThan(1000);
    expect(warned).toBeGreaterThan(1500);
  });

  // Link text (warnings quote keys and values) reaches the page only as text: no module writes HTML at all.
  it('no web module writes markup (innerHTML, outerHTML, insertAdjacentHTML, document.write)', () => {
    const sinks = /\.(innerHTML|outerHTML)\s*=|insertAdjacentHTML|document\.write|createContextualFragment/;
    const offenders: string[] = [];
    const walk = (dir: string): void => {
      for (const entry of readdirSync(dir, { withFileTypes: true })) {
        const path = join(dir, entry.name);
        if (entry.isDirectory()) walk(path);
        else if (/\.(ts|js|mjs)$/.test(entry.name) && sinks.test(readFileSync(path, 'utf8'))) offenders.push(path);
      }
    };
    walk(fileURLToPath(new URL('../../web/', import.meta.url)));
    expect(offenders).toEqual([]);
  });
});
