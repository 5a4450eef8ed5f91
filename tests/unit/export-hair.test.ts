// The .hair exporter, read back with an independent DataView reader (support/hairReader.ts): header fields, exact
// byte length, segments omitted or written, bit-exact points / thickness / colours, compact vs full, gradient,
// info text, odd offsets inside a bigger buffer, and the 65535-segment limit.
import { describe, expect, it } from 'vitest';
import { exportHair, hairLayout, writeHair } from '../../web/io/exportHair';
import { readHair } from './support/hairReader';
import { makeStrands, sampleSpecs, type Strands } from './support/syntheticStrands';

const HEADER = 128;

function strandPoints(b: Strands, s: number, size: number, values: ArrayLike<number>): number[] {
  return Array.from({ length: size * (b.offsets[s + 1] - b.offsets[s]) }, (_, k) => values[size * b.offsets[s] + k]);
}

function expectSame(actual: ArrayLike<number>, expected: ArrayLike<number>): void {
  expect(actual.length).toBe(expected.length);
  let mismatch = -1;
  for (let i = 0; i < actual.length && mismatch < 0; i++) if (!Object.is(actual[i], expected[i])) mismatch = i;
  expect(mismatch, `first mismatch at ${mismatch}`).toBe(-1);
}

describe('.hair export', () => {
  it('uniform point counts: no segments array, the count in the header; exact byte length', () => {
    const b = makeStrands(Array.from({ length: 9 }, (_, i) => ({ tube: i % 3, points: 6 })), { white: true });
    const bytes = exportHair(b);
    const P = b.positions.length / 3;
    // points + thickness (widths taper); colour is all white → header default.
    expect(bytes.byteLength).toBe(HEADER + 12 * P + 4 * P);
    const f = readHair(bytes);
    expect(f.hairCount).toBe(9);
    expect(f.pointCount).toBe(P);
    expect(f.flags).toBe(0b00110);
    expect(f.hasSegments).toBe(false);
    expect(f.defaultSegments).toBe(5);
    expect(f.defaultColor).toEqual([1, 1, 1]);
    expect(f.defaultTransparency).toBe(0);
    expect(f.colors).toBeNull();
    expectSame(f.points, b.positions);
    expectSame(f.thickness!, b.width);
    expect(f.info).toBe('hairtubes: 3 tubes, 9 strands, 54 points');
  });

  it('varying point counts: segments per hair, points, thickness and per-point colour in buffer order', () => {
    const b = makeStrands(sampleSpecs());
    const bytes = exportHair(b);
    const S = b.tube.length, P = b.positions.length / 3;
    expect(bytes.byteLength).toBe(HEADER + 2 * S + 12 * P + 4 * P + 12 * P);
    const f = readHair(bytes);
    expect(f.flags).toBe(0b10111);
    expect(f.segments).toEqual(sampleSpecs().map((s) => s.points - 1));
    expectSame(f.points, b.positions);
    expectSame(f.thickness!, b.width);
    // Per-strand colour repeated on every point of the strand.
    const expected: number[] = [];
    for (let s = 0; s < S; s++) for (let p = b.offsets[s]; p < b.offsets[s + 1]; p++) expected.push(...b.color.subarray(3 * s, 3 * s + 3));
    expectSame(f.colors!, expected);
  });

  it('compact: false writes segments, thickness and colour even when they are uniform', () => {
    const b = makeStrands(Array.from({ length: 4 }, () => ({ tube: 0, points: 3 })), { white: true });
    b.width.fill(0.02);
    const compact = readHair(exportHair(b));
    expect(compact.flags).toBe(0b00010);
    expect(compact.defaultThickness).toBe(Math.fround(0.02));
    expect(compact.thickness).toBeNull();
    const full = readHair(exportHair(b, { compact: false }));
    expect(full.flags).toBe(0b10111);
    expect(full.segments).toEqual([2, 2, 2, 2]);
    expectSame(full.thickness!, b.width);
    expectSame(full.colors!, new Float32Array(3 * 12).fill(1));
    expect(exportHair(b, { compact: false }).byteLength).toBe(HEADER + 2 * 4 + (12 + 4 + 12) * 12);
  });

  it('colour options: an S × 3 override and a root → tip gradient over t', () => {
    const b = makeStrands(sampleSpecs());
    const colors = Float32Array.from({ length: 3 * b.tube.length }, (_, i) => (i % 7) / 8);
    const gradient = { root: [1, 0.5, 0] as const, tip: [0.25, 1, 2] as const };
    const f = readHair(exportHair(b, { colors, gradient }));
    const expected: number[] = [];
    for (let s = 0; s < b.tube.length; s++) {
      for (let p = b.offsets[s]; p < b.offsets[s + 1]; p++) {
        for (let c = 0; c < 3; c++) expected.push(Math.fround(colors[3 * s + c] * (gradient.root[c] + (gradient.tip[c] - gradient.root[c]) * b.t[p])));
      }
    }
    expectSame(f.colors!, expected);
  });

  it('info: custom text, ASCII only, cut to 87 characters, zero padded; transparency default', () => {
    const b = makeStrands([{ tube: 0, points: 2 }]);
    const long = `é${'x'.repeat(100)}`;
    const bytes = exportHair(b, { info: long, transparency: 0.25 });
    const f = readHair(bytes);
    expect(f.info).toBe(`?${'x'.repeat(86)}`);
    expect(bytes[40 + 87]).toBe(0);
    expect(f.defaultTransparency).toBe(0.25);
    expect(f.transparency).toBeNull();
    const short = exportHair(b, { info: 'abc' });
    expect([...short.subarray(40, 128)].slice(3).every((v) => v === 0)).toBe(true);
    expect(readHair(short).info).toBe('abc');
  });

  it('writeHair at an odd offset inside a bigger buffer: same bytes, nothing else touched', () => {
    const b = makeStrands(sampleSpecs(), { seed: 11 });
    const alone = exportHair(b);
    const target = new Uint8Array(alone.byteLength + 64).fill(0xa5);
    const inner = target.subarray(3); // a view that itself starts at an odd byte offset
    const written = writeHair(inner, 8, b);
    expect(written).toBe(alone.byteLength);
    const file = target.subarray(11, 11 + written);
    expect(file).toEqual(alone);
    expect(target.subarray(0, 11).every((v) => v === 0xa5)).toBe(true);
    expect(target.subarray(11 + written).every((v) => v === 0xa5)).toBe(true);
    // The reader too works through the view's own offset.
    expectSame(readHair(file).points, b.positions);
    expect(() => writeHair(new Uint8Array(alone.byteLength - 1), 0, b)).toThrow(RangeError);
  });

  it('hairLayout announces exactly what exportHair writes', () => {
    const b = makeStrands(sampleSpecs());
    const layout = hairLayout(b);
    const bytes = exportHair(b);
    expect(layout.byteLength).toBe(bytes.byteLength);
    const f = readHair(bytes);
    expect([layout.hairs, layout.points, layout.flags]).toEqual([f.hairCount, f.pointCount, f.flags]);
  });

  it('at most 65535 segments per hair, whether or not the segments array is written', () => {
    const ok = makeStrands([{ tube: 0, points: 65536 }]);
    expect(readHair(exportHair(ok)).defaultSegments).toBe(65535);
    const tooLong = makeStrands([{ tube: 0, points: 65537 }]);
    expect(() => exportHair(tooLong)).toThrow(/65536 segments.*at most 65535/);
    const mixed = makeStrands([{ tube: 0, points: 3 }, { tube: 0, points: 70000 }]);
    expect(() => exportHair(mixed, { compact: false })).toThrow(RangeError);
  });

  it('strands under two points are left out; no strands gives a bare header', () => {
    const b = makeStrands([{ tube: 0, points: 1 }, { tube: 1, points: 4 }, { tube: 1, points: 0 }]);
    const f = readHair(exportHair(b));
    expect(f.hairCount).toBe(1);
    expectSame(f.points, b.positions.subarray(3));
    const empty = exportHair(makeStrands([]));
    expect(empty.byteLength).toBe(HEADER);
    expect(readHair(empty)).toMatchObject({ hairCount: 0, pointCount: 0, flags: 0b10 });
  });

  it('rejects wrong-sized buffers and options', () => {
    const b = makeStrands(sampleSpecs());
    expect(() => exportHair({ ...b, width: new Float32Array(2) })).toThrow(/width has 2 values/);
    expect(() => exportHair(b, { colors: new Float32Array(4) })).toThrow(/colors/);
    expect(() => exportHair(b, { transparency: NaN })).toThrow(/transparency/);
  });
});
