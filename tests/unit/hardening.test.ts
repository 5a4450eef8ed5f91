// Issue 12 (hardening) through the wasm core, as the CLI and the page meet it: error messages that survive
// invalid UTF-8 with their line and reason, a byte-order mark, a params document nested 10,000 deep, the strand
// memory limit answered before anything is built, n-gons of thousands of corners, and an exhausted wasm heap as
// a clean error after which the same core still answers stats() and grooms again.
import { spawnSync } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { afterAll, describe, expect, it, vi } from 'vitest';
import { loadCoreNode } from '../../web/core/loadCoreNode';
import { applyParamsPatch, nestsDeeperThan, PARAMS_TOO_DEEP } from '../../web/core/params';
import { CORE_SCHEMA, coreDefaults } from '../../web/core/coreSchema';
import { CoreSession } from '../../web/core/session';
import { HairtubesError } from '../../web/core/errors';
import { readStyleJson } from '../../web/io/exportStyle';

const root = fileURLToPath(new URL('../../', import.meta.url));
const tmp = mkdtempSync(join(tmpdir(), 'hairtubes-hardening-'));
afterAll(() => rmSync(tmp, { recursive: true, force: true }));
vi.setConfig({ testTimeout: 180_000 });

function file(name: string, bytes: string | Uint8Array): string {
  const path = join(tmp, name);
  writeFileSync(path, bytes);
  return path;
}

function cli(...args: string[]) {
  const started = performance.now();
  const r = spawnSync(process.execPath, [join(root, 'cli/bin.mjs'), ...args], { cwd: root, encoding: 'utf8', maxBuffer: 64 << 20 });
  return { code: r.status, stdout: r.stdout, stderr: r.stderr, seconds: (performance.now() - started) / 1000 };
}

/** An open tube of `around` × `along` quads along z, offset by `x`, as OBJ lines from vertex number `base` + 1. */
function tubeObj(around: number, along: number, x = 0, base = 0): { v: string[]; f: string[] } {
  const v: string[] = [];
  const f: string[] = [];
  for (let j = 0; j < along; j++) {
    for (let i = 0; i < around; i++) {
      const a = (2 * Math.PI * i) / around;
      v.push(`v ${(x + 0.2 * Math.cos(a)).toFixed(5)} ${(0.2 * Math.sin(a)).toFixed(5)} ${((2 * j) / (along - 1)).toFixed(5)}`);
    }
  }
  for (let j = 0; j + 1 < along; j++) {
    for (let i = 0; i < around; i++) {
      const a = base + j * around + i + 1, b = base + j * around + ((i + 1) % around) + 1;
      f.push(`f ${a} ${b} ${b + around} ${a + around}`);
    }
  }
  return { v, f };
}

function tubesObj(count: number): string {
  const v: string[] = [], f: string[] = [];
  for (let k = 0; k < count; k++) {
    const t = tubeObj(8, 6, k, v.length);
    v.push(...t.v);
    f.push(...t.f);
  }
  return `${[...v, ...f].join('\n')}\n`;
}

describe('reader errors keep their line and reason (../shared/repro)', () => {
  const cut = `v 0 0 x${'é'.repeat(40)}\n`;  // a number cut inside a UTF-8 character at byte 32
  it.each([
    ['obj_badnumber_invalid_utf8.obj', Uint8Array.from([...Buffer.from('v 0 0 '), 0xff, 0x0a]), "line 1: bad number '\\xFF'"],
    ['obj_badnumber_valid_utf8_cut_at_32_bytes.obj', cut, `line 1: bad number 'x${'é'.repeat(15)}…'`],
    ['ply_header_invalid_utf8.ply', Uint8Array.from([...Buffer.from('ply\n'), 0xff, 0x0a]), "PLY header line 2: unknown keyword '\\xFF'"],
  ])('%s', (name, bytes, message) => {
    const r = cli('groom', file(name, bytes));
    expect(r.code).toBe(2);
    expect(r.stderr).toBe(`hairtubes: ${join(tmp, name)}: ${message}\n`);
  });

  it('an OBJ starting with a UTF-8 byte-order mark grooms', () => {
    const r = cli('groom', file('bom.obj', `\ufeff${tubesObj(1)}`));
    expect(r.stderr).toContain('groomed 1/1 tubes');
    expect(r.code).toBe(0);
  });
});

describe('a params document nested 10,000 deep', () => {
  const deep = `{"density": {"keys": ${'['.repeat(10000)}${']'.repeat(10000)}}}`;

  it('the CLI refuses it by name, with no stack trace', () => {
    const r = cli('groom', file('one.obj', tubesObj(1)), '--style', file('deep.json', deep));
    expect(r.code).toBe(2);
    expect(r.stderr).toBe(`hairtubes: --style ${join(tmp, 'deep.json')}: ${PARAMS_TOO_DEEP}\n`);
  });

  it('the page\'s validator, its style reader and the core refuse it with the same message', () => {
    const value: unknown = JSON.parse(deep);
    expect(nestsDeeperThan(value)).toBe(true);
    expect(applyParamsPatch(CORE_SCHEMA, coreDefaults(), value)).toEqual({ ok: false, message: PARAMS_TOO_DEEP });
    expect(() => readStyleJson(deep)).toThrow(`style: ${PARAMS_TOO_DEEP}`);
    expect(PARAMS_TOO_DEEP).toBe('parameters nest deeper than 64 levels of arrays and objects');
    // 64 levels are measured as 64; the params document itself is 4 deep.
    const at = (n: number): unknown => (n === 0 ? 1 : [at(n - 1)]);
    expect(nestsDeeperThan(at(64))).toBe(false);
    expect(nestsDeeperThan(at(65))).toBe(true);
    expect(nestsDeeperThan({ density: { keys: [[0, 1]] } }, 3)).toBe(true);
    expect(nestsDeeperThan({ density: { keys: [[0, 1]] } }, 4)).toBe(false);
  });

  it('CoreSession.setParams and the core\'s parser refuse it too', async () => {
    const core = await loadCoreNode();
    const session = new CoreSession(core);
    try {
      expect(() => session.setParams(JSON.parse(deep) as Record<string, unknown>)).toThrow(PARAMS_TOO_DEEP);
      const p = new core.Pipeline();
      expect(JSON.parse(p.setParams(deep))).toEqual({ ok: false, code: 'invalid-argument', message: PARAMS_TOO_DEEP, tube: -1 });
      p.delete();
    } finally {
      session.dispose();
    }
  });
});

describe('limits before allocation', () => {
  it('3,000 tiny triangles at 4,000 hairs: the strand memory, named, within seconds (was a wasm abort)', () => {
    const v: string[] = [], f: string[] = [];
    for (let k = 0; k < 3000; k++) {
      const x = k % 60, y = Math.floor(k / 60);
      v.push(`v ${x} ${y} 0`, `v ${x + 0.01} ${y} 0`, `v ${x} ${y + 0.01} 0`);
      f.push(`f ${3 * k + 1} ${3 * k + 2} ${3 * k + 3}`);
    }
    const r = cli('groom', file('tiny_triangles.obj', `${[...v, ...f].join('\n')}\n`));
    expect(r.stderr).toBe(`hairtubes: ${join(tmp, 'tiny_triangles.obj')}: groom needs 16 GB of strand buffers ` +
      '(3,000 tubes × 4,000 hairs × 32 points); the limit is 1.5 GB (limits.strandMemory) — lower hairs per tube or isolines\n');
    expect(r.code).toBe(2);
    expect(r.seconds).toBeLessThan(30);
  });

  it('one 5,000-gon answers within seconds and names the face it triangulated (was no answer in 60 s)', () => {
    const n = 5000;
    const v = Array.from({ length: n }, (_, i) => `v ${Math.cos((2 * Math.PI * i) / n).toFixed(6)} ${Math.sin((2 * Math.PI * i) / n).toFixed(6)} 0`);
    const path = file('ngon_5000.obj', `${v.join('\n')}\nf ${Array.from({ length: n }, (_, i) => i + 1).join(' ')}\n`);
    const groom = cli('groom', path);
    expect(groom.code).toBe(0);
    expect(groom.seconds).toBeLessThan(30);
    const info = JSON.parse(cli('info', path).stdout) as { tubes: Array<{ warnings: string[] }> };
    expect(info.tubes[0].warnings).toContain('file face 0 (5000 corners) split into 8324 triangles round 1663 added vertices: faces of more than 64 corners are triangulated first');
    // Six decimals put runs of three corners on one line: a triangulation of the corners alone had ears of no area there.
    expect(groom.stderr).toContain('groomed 1/1 tubes');
  });
});

describe('an exhausted wasm heap', () => {
  // Six small tubes at 200,000 hairs × 128 isolines: 1 GB of strands each, past wasm32's 2 GB after a few.
  const params = JSON.stringify({ hairsPerTube: 200000, isolines: 128, limits: { strandMemory: 1000 } });

  it('is a clean resource-limit error; the same core then answers stats() and grooms again', async () => {
    const core = await loadCoreNode();
    const p = new core.Pipeline();
    try {
      expect(JSON.parse(p.loadMesh(new TextEncoder().encode(tubesObj(6)), 'obj'))).toEqual({ ok: true });
      expect(JSON.parse(p.setParams(params))).toEqual({ ok: true });
      const ran = JSON.parse(p.run()) as { ok: boolean; code: string; message: string };
      expect(ran.ok).toBe(false);
      expect(ran.code).toBe('resource-limit');
      expect(ran.message).toMatch(/^out of memory after [0-5] of 6 tubes; lower hairs per tube or isolines/);
      const stats = JSON.parse(p.stats()) as { tubes: Array<{ status: string; message: string }> };
      expect(stats.tubes.map((t) => t.status)).toEqual(Array(6).fill('resource-limit'));
      expect(stats.tubes[0].message).toBe('tube 0: not groomed: the groom ran out of memory');
      expect(JSON.parse(p.setParams('{"hairsPerTube": 100, "isolines": "auto"}'))).toEqual({ ok: true });
      expect(JSON.parse(p.run())).toEqual({ ok: true });
      const again = JSON.parse(p.stats()) as { totals: { groomed: number; strands: number } };
      expect(again.totals).toMatchObject({ groomed: 6, strands: 600 });
    } finally {
      p.delete();
    }
  });

  it('a failed run keeps CoreSession usable (HairtubesError, not an abort)', async () => {
    const session = new CoreSession(await loadCoreNode());
    try {
      session.loadMesh(new TextEncoder().encode(tubesObj(2)), 'obj');
      session.setParams({ hairsPerTube: 200000, isolines: 32, limits: { strandMemory: 0.1 } });
      let error: unknown;
      try { session.run(); } catch (e) { error = e; }
      expect(error).toBeInstanceOf(HairtubesError);
      expect((error as HairtubesError).code).toBe('resource-limit');
      expect((error as HairtubesError).message).toBe('groom needs 544 MB of strand buffers (2 tubes × 200,000 hairs × 32 points); ' +
        'the limit is 100 MB (limits.strandMemory) — lower hairs per tube or isolines');
      session.setParams({ hairsPerTube: 50 });
      expect(session.run().stats.totals.strands).toBe(100);
    } finally {
      session.dispose();
    }
  });
});
