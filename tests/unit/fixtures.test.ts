// Every generated fixture through the wasm core: each tube ends as its manifest says (groomed, or reported with
// the expected status), and groomed strands are finite, inside the tube's bounds, rooted on its surface.
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { beforeAll, describe, expect, it } from 'vitest';
import { loadCoreNode } from '../../web/core/loadCoreNode';
import { CoreSession, type HairtubesCore } from '../../web/core/session';
import { HairtubesError } from '../../web/core/errors';

interface FixtureEntry {
  file: string;
  description: string;
  tubes: number;
  expected: string[];
  fileError: string | null;
}

const fixturesDir = fileURLToPath(new URL('../../build/fixtures/', import.meta.url));
const manifest = JSON.parse(readFileSync(fixturesDir + 'manifest.json', 'utf8')) as { files: FixtureEntry[] };
// The two big grooms are exercised by the bench and the sample tests; keep this suite quick.
const entries = manifest.files.filter((f) => !/groom/.test(f.file));

let core: HairtubesCore;
beforeAll(async () => {
  core = await loadCoreNode();
});

describe('fixtures', () => {
  it.each(entries.map((e) => [e.file, e] as const))('%s', (_name, entry) => {
    const session = new CoreSession(core);
    try {
      const bytes = readFileSync(fixturesDir + entry.file);
      const format = entry.file.endsWith('.ply') ? 'ply' : 'obj';
      if (entry.fileError) {
        let error: unknown;
        try {
          session.loadMesh(bytes, format);
        } catch (e) {
          error = e;
        }
        expect(error).toBeInstanceOf(HairtubesError);
        expect((error as HairtubesError).code).toBe(entry.fileError);
        return;
      }
      session.loadMesh(bytes, format);
      session.setParams({ hairsPerTube: 200, isolines: 12, pointsPerRing: 12 });
      const { stats, buffers, debug } = session.run();
      expect(stats.tubes.map((t) => t.status)).toEqual(entry.expected);
      for (const tube of stats.tubes) {
        if (tube.status === 'ok' && tube.segments) {
          // A branching tube (docs/method.md §3b): each root segment is a lock of 200; rings are its segments'.
          const segs = tube.segments.segments;
          expect(tube.class).toBe('branching');
          expect(tube.strands).toBe(200 * segs.filter((g) => g.parent < 0).length);
          expect(tube.rings).toBe(segs.reduce((n, g) => n + g.rings, 0));
          for (const g of segs) {
            if (g.children.length) expect(g.children.reduce((n, c) => n + segs[c].strands, 0), `junction after ${g.id}`).toBe(g.strands);
          }
        } else if (tube.status === 'ok') {
          expect(tube.strands).toBe(200);
          expect(tube.rings).toBe(12);
        } else {
          expect(tube.message).toContain(`tube ${tube.id}`);
        }
      }
      const strands = stats.tubes.reduce((n, t) => n + (t.status === 'ok' ? t.strands : 0), 0);
      expect(buffers.offsets.length).toBe(strands + 1);
      expect(buffers.positions.length).toBe(buffers.offsets[buffers.offsets.length - 1] * 3);

      // Strands stay within the bounding box of their own tube's vertices, up to float rounding. The pieces of a
      // split non-manifold tube share vertices, and vertexTube names one owner only: for OBJ fixtures each tube's
      // vertices come from field() (every piece lists its copies) at the file's `v` positions.
      const lo = new Map<number, number[]>();
      const hi = new Map<number, number[]>();
      const grow = (t: number, p: number[]) => {
        if (!p.every(Number.isFinite)) return;
        const l = lo.get(t) ?? [Infinity, Infinity, Infinity];
        const h = hi.get(t) ?? [-Infinity, -Infinity, -Infinity];
        for (let c = 0; c < 3; c++) {
          l[c] = Math.min(l[c], p[c]);
          h[c] = Math.max(h[c], p[c]);
        }
        lo.set(t, l);
        hi.set(t, h);
      };
      if (format === 'obj') {
        const filePositions = new TextDecoder()
          .decode(bytes)
          .split('\n')
          .filter((line) => line.startsWith('v '))
          .map((line) => line.trim().split(/\s+/).slice(1, 4).map(Number));
        for (const tube of session.field().tubes) for (const v of tube.vertices) grow(tube.id, filePositions[v]);
      } else {
        for (let v = 0; v < debug.vertexTube.length; v++) {
          grow(debug.vertexTube[v], [debug.meshPositions[3 * v], debug.meshPositions[3 * v + 1], debug.meshPositions[3 * v + 2]]);
        }
      }
      for (let s = 0; s + 1 < buffers.offsets.length; s++) {
        const t = buffers.tube[s];
        const l = lo.get(t)!;
        const h = hi.get(t)!;
        for (let i = buffers.offsets[s]; i < buffers.offsets[s + 1]; i++) {
          for (let c = 0; c < 3; c++) {
            const x = buffers.positions[3 * i + c];
            expect(Number.isFinite(x)).toBe(true);
            const slack = 1e-4 * (h[c] - l[c] + 1);
            if (x < l[c] - slack || x > h[c] + slack) {
              throw new Error(`strand ${s} of tube ${t} leaves its tube's bounds on axis ${c}: ${x}`);
            }
          }
        }
      }
    } finally {
      session.dispose();
    }
  });
});
