// The groom frame (web/core/frame.ts, wasm frame.h) on the page's and the CLI's side: the exports go back to world
// coordinates in double, an identity frame changes no byte, and a tube 1e9 from the origin or scaled by 1e±200
// grooms through the wasm CLI into hair where it belongs (the hardening issue's reproducers: before the frame,
// float32 rounded the far tube's strands to one point, and the scaled ones cleaned to nothing).
import { spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { afterAll, beforeAll, describe, expect, it, vi } from 'vitest';
import { frameOf, IDENTITY_FRAME, isIdentityFrame, type GroomFrame } from '../../web/core/frame';
import type { StrandBuffers } from '../../web/core/session';
import { exportParts } from '../../web/io/exports';
import { HAIR_HEADER_BYTES } from '../../web/io/exportHair';

const root = fileURLToPath(new URL('../../', import.meta.url));
const tmp = mkdtempSync(join(tmpdir(), 'hairtubes-frame-'));
afterAll(() => rmSync(tmp, { recursive: true, force: true }));
vi.setConfig({ testTimeout: 120_000 });

/** Two strands of two points each, tube 0. */
function twoStrands(): StrandBuffers {
  return {
    positions: Float32Array.of(1, 2, 3, 1.5, 2, 3, -1, 0.25, 0, -1, 0.25, 1),
    offsets: Uint32Array.of(0, 2, 4),
    tube: Uint32Array.of(0, 0),
    r: Float32Array.of(0.5, 0.5),
    theta: Float32Array.of(0, 1),
    flags: Uint32Array.of(0, 0),
    rootUV: Float32Array.of(0, 0, 0, 0),
    color: Float32Array.of(1, 1, 1, 1, 1, 1),
    t: Float32Array.of(0, 1, 0, 1),
    width: Float32Array.of(0.01, 0.005, 0.01, 0.005),
    clump: Uint32Array.of(0, 0),
  } as StrandBuffers;
}

const far: GroomFrame = { origin: [1e9 + 0.5, -2e9, 3], scale: 1 };

function text(parts: ReturnType<typeof exportParts>): string {
  if ('bytes' in parts) throw new Error('expected text');
  return [...parts.text].join('');
}

describe('the frame record', () => {
  it('is the identity when absent or malformed, and is checked', () => {
    expect(frameOf(undefined)).toEqual(IDENTITY_FRAME);
    expect(frameOf({ frame: { origin: [1, 2], scale: 1 } })).toEqual(IDENTITY_FRAME);
    expect(frameOf({ frame: { origin: [1, 2, Number.NaN], scale: 1 } })).toEqual(IDENTITY_FRAME);
    expect(frameOf({ frame: { origin: [1, 2, 3], scale: 0 } })).toEqual(IDENTITY_FRAME);
    expect(frameOf({ frame: { origin: [1, 2, 3], scale: 0.25 } })).toEqual({ origin: [1, 2, 3], scale: 0.25 });
    expect(isIdentityFrame(IDENTITY_FRAME)).toBe(true);
    expect(isIdentityFrame(far)).toBe(false);
  });
});

describe('exports in a frame', () => {
  it('an identity frame writes exactly what no frame writes, in every strands kind', () => {
    for (const kind of ['obj', 'json', 'usda'] as const) {
      expect(text(exportParts(kind, { buffers: twoStrands(), frame: { origin: [0, 0, 0], scale: 1 } })))
        .toBe(text(exportParts(kind, { buffers: twoStrands() })));
    }
    const hair = (frame?: GroomFrame) => (exportParts('hair', { buffers: twoStrands(), frame }) as { bytes: Uint8Array }).bytes;
    expect(hair({ origin: [0, 0, 0], scale: 1 })).toEqual(hair());
  });

  it('OBJ writes world coordinates, origin + scale · point, in double', () => {
    const obj = text(exportParts('obj', { buffers: twoStrands(), frame: far }));
    const v = obj.split('\n').filter((l) => l.startsWith('v ')).map((l) => l.slice(2).split(' ').map(Number));
    expect(v[0]).toEqual([1e9 + 1.5, -2e9 + 2, 6]);
    expect(v[1]).toEqual([1e9 + 2, -2e9 + 2, 6]);
    expect(v[3]).toEqual([1e9 - 0.5, -2e9 + 0.25, 4]);
    const scaled = text(exportParts('obj', { buffers: twoStrands(), frame: { origin: [0, 0, 0], scale: 2 ** 600 } }));
    expect(Number(scaled.split('\n').find((l) => l.startsWith('v '))?.split(' ')[1])).toBe(2 ** 600);
  });

  it('USD keeps the float32 points and puts the frame on the root prim in double', () => {
    const usd = text(exportParts('usda', { buffers: twoStrands(), frame: { origin: [1e9 + 0.5, -2e9, 3], scale: 4 } }));
    expect(usd).toContain('double3 xformOp:translate = (1000000000.5, -2000000000, 3)');
    expect(usd).toContain('double3 xformOp:scale = (4, 4, 4)');
    expect(usd).toContain('uniform token[] xformOpOrder = ["xformOp:translate", "xformOp:scale"]');
    expect(usd).toContain('point3f[] points = [(1, 2, 3), (1.5, 2, 3)');
    // The root prim's transform comes before its children.
    expect(usd.indexOf('xformOp:translate')).toBeLessThan(usd.indexOf('def BasisCurves'));
    // groom_width is a primvar, which the prim's scale does not reach: it is scaled itself (× 4, in cm of 1 cm units).
    expect(usd).toMatch(/groom_width = \[0\.04, 0\.02/);
  });

  it('JSON keeps the buffers bit for bit and adds the frame', () => {
    const doc = JSON.parse(text(exportParts('json', { buffers: twoStrands(), frame: far })));
    expect(doc.frame).toEqual({ origin: far.origin, scale: 1 });
    expect(Float32Array.from(doc.positions)).toEqual(twoStrands().positions);
  });

  it('.hair writes world points and thickness, as float32 (what the format holds)', () => {
    const frame: GroomFrame = { origin: [100, 0, -50], scale: 2 };
    const bytes = (exportParts('hair', { buffers: twoStrands(), frame }) as { bytes: Uint8Array }).bytes;
    const view = new DataView(bytes.buffer, bytes.byteOffset);
    const flags = view.getUint32(12, true);
    const at = HAIR_HEADER_BYTES + (flags & 1 ? 2 * 2 : 0);
    expect([0, 1, 2].map((k) => view.getFloat32(at + 4 * k, true))).toEqual([102, 4, -44]);
    // The thickness array (per point, after the 12 points' positions) is scaled: 0.01 × 2.
    expect(view.getFloat32(at + 12 * 4, true)).toBeCloseTo(0.02, 7);
  });
});

// --- through the wasm CLI -------------------------------------------------------------------------------------------

/**
 * The hardening issue's reproducer shape, an open tube of 16 × 12 quads 10 long, tapered from radius 1 to 0.56 so
 * its root is not a tie between two equal ends; then scaled and moved.
 */
function tubeObj(scale: number, offset: [number, number, number]): string {
  const lines: string[] = [];
  const around = 16, along = 12;
  for (let j = 0; j < along; j++) {
    for (let i = 0; i < around; i++) {
      const a = (2 * Math.PI * i) / around;
      const r = 1 - 0.04 * j;
      const p = [r * Math.cos(a), r * Math.sin(a), (10 * j) / (along - 1)];
      lines.push(`v ${p.map((x, k) => String(x * scale + offset[k])).join(' ')}`);
    }
  }
  for (let j = 0; j + 1 < along; j++) {
    for (let i = 0; i < around; i++) {
      const a = j * around + i + 1, b = j * around + ((i + 1) % around) + 1;
      lines.push(`f ${a} ${b} ${b + around} ${a + around}`);
    }
  }
  return `${lines.join('\n')}\n`;
}

function groomToObj(name: string, obj: string): { stats: { frame: GroomFrame; totals: { strands: number } }; points: number[][] } {
  const mesh = join(tmp, `${name}.obj`), out = join(tmp, `${name}-strands.obj`);
  writeFileSync(mesh, obj);
  const r = spawnSync(process.execPath, [join(root, 'cli/bin.mjs'), 'groom', mesh, '--hairs-per-tube', '200', '--stats', '-o', out],
    { cwd: root, encoding: 'utf8', maxBuffer: 64 << 20 });
  expect(r.status, r.stderr).toBe(0);
  const points = readFileSync(out, 'utf8').split('\n').filter((l) => l.startsWith('v ')).map((l) => l.slice(2).split(' ').map(Number));
  return { stats: JSON.parse(r.stdout), points };
}

/** Per axis, the smallest and largest coordinate. */
function bounds(points: number[][]): { lo: number[]; hi: number[] } {
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (const p of points) for (let k = 0; k < 3; k++) { lo[k] = Math.min(lo[k], p[k]); hi[k] = Math.max(hi[k], p[k]); }
  return { lo, hi };
}

describe('the CLI grooms tubes far away and of extreme sizes (wasm)', () => {
  let reference: ReturnType<typeof groomToObj>;
  beforeAll(() => { reference = groomToObj('near', tubeObj(1, [0, 0, 0])); });

  it('an ordinary tube keeps the identity frame', () => {
    expect(reference.stats.frame).toEqual({ origin: [0, 0, 0], scale: 1 });
    expect(reference.stats.totals.strands).toBe(200);
  });

  for (const distance of [1e6, 1e9]) {
    it(`a tube ${distance.toExponential()} from the origin: the same hair, moved (was collapsed)`, () => {
      const offset: [number, number, number] = [distance, distance, distance];
      const far = groomToObj(`far${distance}`, tubeObj(1, offset));
      expect(far.stats.frame.scale).toBe(1);
      expect(far.stats.frame.origin[0]).toBeCloseTo(distance, 6);
      expect(far.points.length).toBe(reference.points.length);
      let worst = 0;
      for (let i = 0; i < far.points.length; i++) {
        for (let k = 0; k < 3; k++) worst = Math.max(worst, Math.abs(far.points[i][k] - offset[k] - reference.points[i][k]));
      }
      expect(worst).toBeLessThan(1e-5 * 10);  // the tube is 10 long
    });
  }

  for (const scale of [1e200, 1e-200, 1e-150]) {
    it(`a tube scaled by ${scale.toExponential()}: hair of the tube's shape at its size (was cleaned to nothing)`, () => {
      const scaled = groomToObj(`scaled${scale}`, tubeObj(scale, [0, 0, 0]));
      expect(scaled.stats.totals.strands).toBe(200);
      const { lo, hi } = bounds(scaled.points), ref = bounds(reference.points);
      for (let k = 0; k < 3; k++) {
        expect((hi[k] - lo[k]) / scale).toBeCloseTo(ref.hi[k] - ref.lo[k], 3);
      }
    });
  }
});
