// Style, fracture and the geodesic layer on the real wasm core (docs/method.md §9–10, §12): a style slider restyles
// without re-solving anything, strays are an exact count, fracture gives K sub-tubes and their layers, and the
// heat-method distance on a cylinder is the distance along its axis.
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { afterEach, beforeAll, describe, expect, it } from 'vitest';
import { loadCoreNode } from '../../web/core/loadCoreNode';
import { CoreSession, type HairtubesCore } from '../../web/core/session';

const here = (p: string) => fileURLToPath(new URL(p, import.meta.url));
const fixtures = here('../../build/fixtures/');
const fixture = (name: string) => new Uint8Array(readFileSync(fixtures + name));

describe('style, fracture and geodesic in the wasm core', () => {
  let core: HairtubesCore;
  const sessions: CoreSession[] = [];
  const open = (file: string) => {
    const s = new CoreSession(core);
    sessions.push(s);
    s.loadMesh(fixture(file), 'auto');
    return s;
  };

  beforeAll(async () => {
    core = await loadCoreNode();
  });
  afterEach(() => {
    for (const s of sessions.splice(0)) s.dispose();
  });

  it('style sliders restyle the cached strands: no eigen solve, no strand rebuild, exact stray count', () => {
    const s = open('tube_bent_tapered.obj');
    s.setParams({ field: 'fiedler', hairsPerTube: 800 });  // an eigen solve, so its counter means something
    const plain = s.run({ debug: false });
    const c0 = s.counters();
    expect(c0.eigenSolves).toBe(1);

    s.setParams({ strays: { percent: 2.5 } as never });
    const styled = s.run({ debug: false });
    s.setParams({ clump: { count: 6, strength: 0.5 } as never, frizz: { amplitude: 0.1 } as never });
    const more = s.run({ debug: false });
    const c1 = s.counters();
    expect(c1.eigenSolves).toBe(c0.eigenSolves);
    expect(c1.fields).toBe(c0.fields);
    expect(c1.rings).toBe(c0.rings);
    expect(c1.strands).toBe(c0.strands);
    expect(c1.styles).toBeGreaterThan(c0.styles);

    expect(styled.stats.tubes[0].strays).toBe(20);  // round(2.5 % of 800)
    let flagged = 0;
    for (const f of styled.buffers.flags) flagged += (f >> 1) & 1;
    expect(flagged).toBe(20);
    expect(styled.stats.checksum).not.toBe(plain.stats.checksum);
    expect(more.stats.checksum).not.toBe(styled.stats.checksum);
    expect(more.buffers.clump.length).toBe(800);
    expect(Math.max(...more.buffers.clump)).toBeLessThan(6);
    expect(new Set(more.buffers.clump).size).toBeGreaterThan(1);
  });

  it('fracture: K sub-tubes per tube, strands flagged and clumped by cell, outlines and rings as debug layers', () => {
    const s = open('many_tubes.obj');
    s.setParams({ hairsPerTube: 300, fracture: { enabled: true, cells: 4 } as never });
    const r = s.run({ debug: true });
    const groomed = r.stats.tubes.filter((t) => t.status === 'ok');
    expect(groomed.length).toBeGreaterThan(1);
    for (const t of groomed) expect(t.subTubes).toBe(4);
    for (let i = 0; i < r.buffers.flags.length; i++) {
      expect(r.buffers.flags[i] & 4).toBe(4);
      expect(r.buffers.clump[i]).toBeLessThan(4);
    }
    expect(r.debug.cellTube.length).toBe(4 * groomed.length);
    expect(r.debug.cellOffsets.length).toBe(4 * groomed.length + 1);
    expect(r.debug.subTubeInfo.length).toBe(4 * 4 * groomed.length);
    // Every sub-tube has the tube's ring count, and every ring the tube's points per ring.
    const n = s.params().pointsPerRing;
    for (let k = 0; k < r.debug.subTubeInfo.length; k += 4) {
      const [tube, , first, count] = r.debug.subTubeInfo.subarray(k, k + 4);
      expect(count).toBe(r.stats.tubes.find((t) => t.id === tube)!.rings);
      for (let ring = first; ring < first + count; ring++) {
        expect(r.debug.subTubeRingOffsets[ring + 1] - r.debug.subTubeRingOffsets[ring]).toBe(n);
      }
    }
  });

  it('geodesic on a cylinder (r 1, length 4): zero at the root loop, the distance along the axis elsewhere', () => {
    const s = open('cylinder.ply');
    s.setParams({ geodesic: true });
    const r = s.run({ debug: true });
    expect(r.stats.tubes[0].status).toBe('ok');
    const g = r.debug.geodesic;
    const p = r.debug.meshPositions;
    expect(g.length).toBe(p.length / 3);
    // The root end is where the field is 0; the distance runs from there along z.
    const rootZ = p[2 + 3 * r.debug.field.indexOf(Math.min(...r.debug.field))];
    let worst = 0;
    for (let v = 0; v < g.length; v++) {
      expect(Number.isFinite(g[v])).toBe(true);
      worst = Math.max(worst, Math.abs(g[v] - Math.abs(p[3 * v + 2] - rootZ)));
    }
    expect(worst).toBeLessThan(0.02 * 4);  // 2 % of the length (the native test measures ~1e-13 on this mesh)
    expect(r.stats.tubes[0].geodesicMs).toBeGreaterThanOrEqual(0);

    s.setParams({ geodesic: false });
    expect(s.run({ debug: true }).debug.geodesic.length).toBe(0);
  });
});
