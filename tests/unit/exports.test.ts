// The export kinds shared by the app and the CLI (web/io/exports.ts): the kinds table, file names, and — on the
// wasm core — that the guides and sub-tubes gathered from per-tube runs (the app's pool) and from one run over
// every tube (the CLI) are the same bytes.
import { existsSync, readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { beforeAll, describe, expect, it } from 'vitest';
import { CoreSession, type HairtubesCore } from '../../web/core/session';
import {
  EXPORT_KIND_NAMES, EXPORT_KINDS, exportFileName, exportParts, guidesOf, isExportKind, strandsKindOfPath, subTubesOf,
  type TubeGuideSource, tubeSourcesOfRun,
} from '../../web/io/exports';

const here = (p: string) => fileURLToPath(new URL(p, import.meta.url));
const hasWasm = existsSync(here('../../build/wasm/hairtubes.mjs'));
const fixtures = here('../../build/fixtures/');
const hasFixtures = existsSync(`${fixtures}nan.obj`) && existsSync(`${fixtures}many_tubes.obj`);

function text(parts: ReturnType<typeof exportParts>): string {
  if ('bytes' in parts) throw new Error('expected text');
  return [...parts.text].join('');
}

describe('export kinds', () => {
  it('names every kind with its suffix and MIME type', () => {
    expect(EXPORT_KIND_NAMES).toEqual(['obj', 'json', 'usda', 'hair', 'guides', 'subtubes', 'style']);
    expect(EXPORT_KINDS.hair).toEqual({ suffix: 'strands.hair', mime: 'application/octet-stream' });
    expect(isExportKind('usda')).toBe(true);
    expect(isExportKind('toString')).toBe(false);
    expect(exportFileName('sample_groom.obj', 'guides')).toBe('sample_groom-guides.obj');
    expect(exportFileName('', 'style')).toBe('hairtubes-style.json');
  });

  it('picks the strands kind from an output path (the CLI\'s -o)', () => {
    expect(['a.obj', 'b.JSON', 'dir.v2/c.usda', 'd.hair'].map(strandsKindOfPath)).toEqual(['obj', 'json', 'usda', 'hair']);
    expect(['x.txt', 'x', 'dir.obj/x', 'x.guides'].map(strandsKindOfPath)).toEqual([null, null, null, null]);
  });

  it('says what an export is missing', () => {
    expect(() => exportParts('obj', {})).toThrow(/export obj: needs strand buffers/);
    expect(() => exportParts('guides', {})).toThrow(/per-tube layers/);
    expect(JSON.parse(text(exportParts('style', { params: { seed: 3 }, app: 'hairtubes test' })))).toMatchObject({
      format: 'hairtubes-style', params: { seed: 3 }, app: 'hairtubes test',
    });
  });
});

describe.skipIf(!hasWasm || !hasFixtures)('guides and sub-tubes: per-tube runs (app) = one run (CLI)', () => {
  let core: HairtubesCore;
  beforeAll(async () => {
    const { loadCoreNode } = await import('../../web/core/loadCoreNode');
    core = await loadCoreNode();
  });

  function both(file: string, params: object): { app: TubeGuideSource[]; cli: TubeGuideSource[]; groomed: number[] } {
    const session = new CoreSession(core);
    try {
      session.loadMesh(new Uint8Array(readFileSync(fixtures + file)), 'obj');
      session.setParams({ hairsPerTube: 60, ...params });
      const whole = session.run();
      const cli = tubeSourcesOfRun(whole.stats, whole.debug);
      const app: TubeGuideSource[] = [];
      for (let tube = 0; tube < session.tubeCount(); tube++) {
        session.setActiveTubes([tube]);
        const run = session.run();
        app.push({ tube, stats: run.stats.tubes[0], debug: run.debug });
      }
      return { app, cli, groomed: whole.stats.tubes.filter((t) => t.status === 'ok').map((t) => t.id) };
    } finally {
      session.dispose();
    }
  }

  it('a mesh with a failed tube: one guide per groomed tube, named by its id, in both', () => {
    // nan.obj: tube 0 groomed, tube 1 non-finite (no medial polyline).
    const { app, cli, groomed } = both('nan.obj', {});
    expect(groomed).toEqual([0]);
    expect(cli.map((t) => t.tube)).toEqual([0]);
    expect([...guidesOf(cli).tube]).toEqual([0]);
    expect(text(exportParts('guides', { tubes: cli }))).toBe(text(exportParts('guides', { tubes: app })));
  });

  it('fractured grooms give the same sub-tube rings and guide polylines', () => {
    const { app, cli } = both('many_tubes.obj', { fracture: { enabled: true, cells: 3, tubeCells: [], seed: 2, sites: [], section: 0, separation: 0.3, taper: 0 } });
    const a = subTubesOf(app), c = subTubesOf(cli);
    expect(c.info.length).toBeGreaterThan(8 * 4);
    expect(c.info).toEqual(a.info);
    expect(c.ringOffsets).toEqual(a.ringOffsets);
    expect(c.ringPoints).toEqual(a.ringPoints);
    expect(guidesOf(cli)).toEqual(guidesOf(app));
    expect(text(exportParts('subtubes', { tubes: cli }))).toBe(text(exportParts('subtubes', { tubes: app })));
  });
});
