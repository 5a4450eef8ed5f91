// The hand-written hairtubes.d.ts against the runtime module: every declared Pipeline method exists on the prototype
// with the declared arity and returns the declared type, and the prototype has nothing the d.ts does not declare.
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { loadCoreNode } from '../../web/core/loadCoreNode';

const here = (p: string) => fileURLToPath(new URL(p, import.meta.url));
const dts = readFileSync(here('../../wasm/bindings/hairtubes.d.ts'), 'utf8');

interface Declared {
  name: string;
  params: string[];
  returns: string;
}

/** Comments out, whitespace collapsed: the declarations as one line each. */
function stripComments(text: string): string {
  return text.replace(/\/\*[\s\S]*?\*\//g, '').replace(/\/\/.*$/gm, '');
}

function interfaceBody(name: string): string {
  const text = stripComments(dts);
  const start = text.indexOf(`export interface ${name} {`);
  if (start < 0) throw new Error(`hairtubes.d.ts declares no interface ${name}`);
  const open = text.indexOf('{', start);
  let depth = 0;
  for (let i = open; i < text.length; i++) {
    if (text[i] === '{') depth++;
    if (text[i] === '}' && --depth === 0) return text.slice(open + 1, i);
  }
  throw new Error(`unterminated interface ${name}`);
}

/** Method signatures `name(a: A, b: B): R;` of an interface (overloads appear once per declaration). */
function declaredMethods(name: string): Declared[] {
  const body = interfaceBody(name).replace(/\s+/g, ' ');
  const out: Declared[] = [];
  const re = /(\w+)\s*\(([^)]*)\)\s*:\s*([^;]+);/g;
  for (let m = re.exec(body); m; m = re.exec(body)) {
    const params = m[2].trim() === '' ? [] : m[2].split(',').map((p) => p.trim());
    out.push({ name: m[1], params, returns: m[3].trim() });
  }
  return out;
}

/** The members of a string-literal union type alias, e.g. Float32BufferName. */
function unionMembers(alias: string): string[] {
  const text = stripComments(dts);
  const m = new RegExp(`export type ${alias}\\s*=([^;]+);`).exec(text);
  if (!m) throw new Error(`hairtubes.d.ts declares no type ${alias}`);
  return [...m[1].matchAll(/'([^']+)'/g)].map((x) => x[1]);
}

// Embind's own ClassHandle methods, present on every bound class (the d.ts declares only `delete`).
const EMBIND_BUILTINS = new Set(['constructor', 'clone', 'delete', 'isDeleted', 'deleteLater', 'isAliasOf']);

const tubeObj = here('../../build/fixtures/tube_quads.obj');

// One valid call of each method, so its return type can be checked (a new d.ts method must be added here).
function sampleArgs(method: string): unknown[] {
  switch (method) {
    case 'loadMesh': return [new Uint8Array(readFileSync(tubeObj)), 'obj'];
    case 'loadIndexed': return [
      new Float32Array([0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0]), new Uint32Array([0, 1, 2, 3]), new Uint32Array([4]),
      new Float32Array(0), new Float32Array(0),
    ];
    case 'setParams': return ['{"hairsPerTube":200}'];
    case 'setActiveTubes': return ['[]'];
    case 'matrixMarket': return [false];
    case 'buffer': return ['positions'];
    case 'bufferVersion': return ['positions'];
    case 'expansion': return [0];
    case 'pointSpan': return ['positions', 0];
    case 'pointSpanWindow': return ['positions', 0, 50, 60];
    case 'pointSpanWindowBox': return [0, 50, 60];
    case 'pointSpanPoints': return [0];
    case 'strandSpanStrands': return [0];
    case 'strandSpan': return ['rootUV', 0];
    case 'setStyleDeferred': return [false]; // off: the calls after it read the full buffers
    case 'debugAbortOnTube': return [-1]; // off: arming it would abort this module (pool.test.ts does, on its own)
    default: return [];
  }
}

function checkReturn(returns: string, value: unknown): void {
  if (returns === 'string') expect(typeof value).toBe('string');
  else if (returns === 'number') expect(typeof value).toBe('number');
  else if (returns === 'void') expect(value).toBeUndefined();
  else if (returns === 'boolean') expect(typeof value).toBe('boolean');
  else if (returns === 'Float32Array') expect(value).toBeInstanceOf(Float32Array);
  else if (returns === 'Uint32Array') expect(value).toBeInstanceOf(Uint32Array);
  else if (returns === 'Float32Array | null') expect(value === null || value instanceof Float32Array).toBe(true);
  else if (returns === 'number[]') {
    expect(Array.isArray(value)).toBe(true);
    for (const v of value as unknown[]) expect(typeof v).toBe('number');
  } else throw new Error(`no runtime check for return type ${returns}`);
}

describe('hairtubes.d.ts parsing (the test itself)', () => {
  it('finds the Pipeline methods and buffer names', () => {
    const names = declaredMethods('Pipeline').map((m) => m.name);
    expect(names).toContain('loadMesh');
    expect(names).toContain('run');
    expect(names.filter((n) => n === 'buffer')).toHaveLength(2); // the two overloads
    expect(unionMembers('Float32BufferName')).toContain('positions');
    expect(unionMembers('Uint32BufferName')).toContain('offsets');
  });
});

describe('Pipeline binding matches hairtubes.d.ts', () => {
  let core: any;
  let pipeline: any;
  const methods = declaredMethods('Pipeline');

  beforeAll(async () => {
    core = await loadCoreNode();
    pipeline = new core.Pipeline();
  });
  afterAll(() => {
    if (pipeline && !pipeline.isDeleted()) pipeline.delete();
  });

  it('declares every runtime method, and the runtime has every declared one', () => {
    // Walk the chain: embind puts delete/clone/… on the ClassHandle prototype above Pipeline's own.
    const runtime = new Set<string>();
    for (let proto = Object.getPrototypeOf(pipeline); proto && proto !== Object.prototype; proto = Object.getPrototypeOf(proto)) {
      for (const n of Object.getOwnPropertyNames(proto)) if (typeof proto[n] === 'function') runtime.add(n);
    }
    const declared = new Set(methods.map((m) => m.name));
    for (const name of declared) expect(runtime.has(name), `runtime lacks ${name}`).toBe(true);
    const undeclared = [...runtime].filter((n) => !declared.has(n) && !EMBIND_BUILTINS.has(n));
    expect(undeclared).toEqual([]);
  });

  it.each(methods.filter((m) => m.name !== 'delete').map((m) => [m.name, m] as const))(
    '%s has the declared arity',
    (name, m) => {
      expect(typeof pipeline[name]).toBe('function');
      expect(pipeline[name].length).toBe(m.params.length);
    },
  );

  it('every method returns the declared type (calls in a valid order)', () => {
    // loadMesh first so the later calls have a mesh; run before the records and buffers.
    const order = ['loadMesh', 'loadIndexed', 'loadMesh', 'setParams', 'params', 'schema', 'setActiveTubes', 'setStyleDeferred', 'run', 'tubeCount',
      'report', 'stats', 'statsWithoutChecksum', 'field', 'counters', 'matrixMarket', 'fileVertexMap', 'buffer', 'bufferVersion', 'positionsBox', 'pointSpanCount', 'pointSpanPoints', 'pointSpan', 'pointSpanWindow', 'pointSpanWindowBox', 'strandSpanStrands', 'strandSpan', 'expansion', 'debugAbortOnTube'];
    const declaredNames = new Set(methods.map((m) => m.name));
    for (const name of declaredNames) if (name !== 'delete') expect(order, `add ${name} to this test`).toContain(name);
    for (const name of order) {
      const m = methods.find((x) => x.name === name)!;
      const value = pipeline[name](...sampleArgs(name));
      if (name === 'buffer') expect(value).toBeInstanceOf(Float32Array);
      else checkReturn(m.returns, value);
      if (name === 'bufferVersion') expect(value, 'positions were written by run').toBeGreaterThan(0);
      if (name === 'positionsBox') {
        const box = value as number[];
        expect(box).toHaveLength(6);
        for (let k = 0; k < 3; k++) expect(box[k], 'the groomed tube has points').toBeLessThan(box[k + 3]);
      }
      if (name === 'expansion') expect((value as Uint32Array)[0], 'one strand set: the groomed tube').toBe(1);
      if (name === 'pointSpanCount') expect(value, 'one strand set: the groomed tube').toBe(1);
      if (name === 'pointSpanPoints') {
        expect(value, 'the set\'s points').toBe(pipeline.buffer('offsets').at(-1));
        expect(pipeline.pointSpanPoints(1), 'past the spans').toBe(0);
      }
      if (name === 'pointSpan') {
        // The one set's points are the buffer's; past the spans, or another name, null.
        const span = (value as Float32Array).slice();
        expect(span.length).toBe(3 * 200 * (pipeline.buffer('offsets')[1] ?? 0));
        expect(span).toEqual(pipeline.buffer('positions').slice());
        expect(pipeline.pointSpan('positions', 1)).toBeNull();
        expect(pipeline.pointSpan('offsets' as 't', 0)).toBeNull();
        expect(pipeline.pointSpan('t', 0)!.slice()).toEqual(pipeline.buffer('t').slice());
      }
      if (name === 'pointSpanWindow') {
        // Strands 50 … 109 of the one set: their points of the whole span; clipped past the set; null past the spans.
        const P = pipeline.buffer('offsets')[1];
        expect((value as Float32Array).slice()).toEqual(pipeline.buffer('positions').slice(50 * P * 3, 110 * P * 3));
        expect(pipeline.pointSpanWindow('width', 0, 190, 99)!.slice()).toEqual(pipeline.buffer('width').slice(190 * P));
        expect(pipeline.pointSpanWindow('t', 0, 500, 3)!.length, 'a window past the set is empty').toBe(0);
        expect(pipeline.pointSpanWindow('positions', 1, 0, 3)).toBeNull();
        expect(pipeline.pointSpanWindow('flags' as 't', 0, 0, 3)).toBeNull();
      }
      if (name === 'pointSpanWindowBox') {
        const P = pipeline.buffer('offsets')[1];
        const points = (pipeline.buffer('positions') as Float32Array).slice(50 * P * 3, 110 * P * 3);
        const want = [0, 1, 2].map((c) => Math.min(...points.filter((_, i) => i % 3 === c)))
          .concat([0, 1, 2].map((c) => Math.max(...points.filter((_, i) => i % 3 === c))));
        expect(value).toEqual(want);
        expect(pipeline.pointSpanWindowBox(0, 500, 3), 'no points').toEqual([Infinity, Infinity, Infinity, -Infinity, -Infinity, -Infinity]);
      }
      if (name === 'strandSpanStrands') {
        expect(value, 'the set\'s strands').toBe(pipeline.buffer('offsets').length - 1);
        expect(pipeline.strandSpanStrands(1), 'past the spans').toBe(0);
      }
      if (name === 'strandSpan') {
        // The one set's attributes are the buffers' (which the core concatenates when asked); else null.
        expect((value as Float32Array).slice()).toEqual(pipeline.buffer('rootUV').slice());
        for (const attribute of ['r', 'theta', 'color'] as const) {
          expect(pipeline.strandSpan(attribute, 0)!.slice(), attribute).toEqual(pipeline.buffer(attribute).slice());
        }
        expect(pipeline.strandSpan('r', 1)).toBeNull();
        expect(pipeline.strandSpan('flags' as 'r', 0)).toBeNull();
      }
      // Every string reply except Matrix Market text is JSON; the status replies say ok.
      if (typeof value === 'string' && name !== 'matrixMarket') {
        const parsed = JSON.parse(value);
        if (m.returns === 'string' && ['loadMesh', 'loadIndexed', 'setParams', 'setActiveTubes', 'run'].includes(name)) {
          expect(parsed, `${name} status`).toEqual({ ok: true });
        }
      }
    }
    expect(pipeline.tubeCount()).toBe(1);
  });

  it('buffer(name) returns a Float32Array or Uint32Array exactly as the overloads declare', () => {
    const f32 = unionMembers('Float32BufferName');
    const u32 = unionMembers('Uint32BufferName');
    expect(f32.length + u32.length).toBeGreaterThanOrEqual(21);
    for (const name of f32) expect(pipeline.buffer(name), name).toBeInstanceOf(Float32Array);
    for (const name of u32) expect(pipeline.buffer(name), name).toBeInstanceOf(Uint32Array);
  });

  it('failed calls return a StatusRecord with a declared code instead of throwing', () => {
    const codes = unionMembers('StatusCode');
    const replies = [
      pipeline.setParams('{"noSuchKey":1}'),
      pipeline.setParams('not json'),
      pipeline.setActiveTubes('{"a":1}'),
      pipeline.loadMesh(new Uint8Array([0xff, 0x00, 0x13, 0x37]), 'ply'),
    ];
    for (const reply of replies) {
      const status = JSON.parse(reply);
      expect(status.ok).toBe(false);
      expect(codes).toContain(status.code);
      expect(typeof status.message).toBe('string');
      expect(status.message.length).toBeGreaterThan(0);
      expect(typeof status.tube).toBe('number');
    }
  });

  it('HairtubesCore: version() and the Pipeline constructor', () => {
    const declared = declaredMethods('HairtubesCore').map((m) => m.name);
    expect(declared).toContain('version');
    expect(typeof core.version()).toBe('string');
    expect(core.version()).toMatch(/^\d+\.\d+\.\d+/);
    expect(typeof core.Pipeline).toBe('function');
  });

  it('delete() frees the object (embind marks it deleted)', () => {
    const p = new core.Pipeline();
    expect(p.delete()).toBeUndefined();
    expect(p.isDeleted()).toBe(true);
  });
});
