// The validation report panel on a real groom: a one-boundary-loop tube is a card or a closed tip, which only the
// field decides, so the load-time report says "unknown"; once the tubes are groomed the report shows the core's
// classes (the stats' per-tube class). Runs the real ReportPanel on a fake DOM (support/fakeDom.ts).
import { existsSync, readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { CoreSession, type GroomStats, type ValidationReport } from '../../web/core/session';
import { ReportPanel } from '../../web/app/shell/reportPanel';
import { type FakeElement, installFakeDom } from './support/fakeDom';

const here = (p: string) => fileURLToPath(new URL(p, import.meta.url));
const fixtures = here('../../build/fixtures/');
const ready = existsSync(here('../../build/wasm/hairtubes.mjs')) && existsSync(`${fixtures}card.obj`) && existsSync(`${fixtures}capped_fan.obj`);

/** OBJ files as one mesh: each file's v / vt indices shifted past the previous files', its vertices moved along x. */
function mergeObj(texts: string[]): string {
  const out: string[] = [];
  let v = 0, vt = 0;
  texts.forEach((text, k) => {
    let dv = 0, dvt = 0;
    for (const line of text.split('\n')) {
      if (line.startsWith('v ')) {
        const [, x, y, z] = line.split(/\s+/).map(Number);
        out.push(`v ${x + 3 * k} ${y} ${z}`);
        dv++;
      } else if (line.startsWith('vt ')) {
        out.push(line);
        dvt++;
      } else if (line.startsWith('f ')) {
        out.push('f ' + line.slice(2).trim().split(/\s+/).map((c) => {
          const [a, b] = c.split('/');
          return b ? `${Number(a) + v}/${Number(b) + vt}` : String(Number(a) + v);
        }).join(' '));
      }
    }
    v += dv;
    vt += dvt;
  });
  return out.join('\n') + '\n';
}

describe.skipIf(!ready)('validation report: the core\'s tube classes', () => {
  let report: ValidationReport;
  let stats: GroomStats;
  let removeDom: () => void;

  beforeAll(async () => {
    const { loadCoreNode } = await import('../../web/core/loadCoreNode');
    const session = new CoreSession(await loadCoreNode());
    const files = ['capped_fan.obj', 'card.obj', 'capped_fan.obj'].map((f) => readFileSync(fixtures + f, 'utf8'));
    session.loadMesh(new TextEncoder().encode(mergeObj(files)), 'obj');
    session.setParams({ hairsPerTube: 50 });
    report = session.report();
    stats = session.run({ debug: false }).stats;
    session.dispose();
    removeDom = installFakeDom();
  });
  afterAll(() => removeDom?.());

  const classesRow = (panel: ReportPanel): string => {
    const row = (panel.dom as unknown as FakeElement).all().find((e) => e.className === 'kv' && e.children[0]?.textContent === 'classes');
    if (!row) throw new Error('no classes row');
    return row.children[1].textContent;
  };

  it('the load-time report cannot tell a card from a closed tip', () => {
    expect(report.tubes.map((t) => t.class)).toEqual(['unknown', 'unknown', 'unknown']);
    expect(stats.tubes.map((t) => t.class)).toEqual(['closed-tip', 'card', 'closed-tip']);
  });

  it('before the groom: the topology guesses; after it: closed-tip 2, card 1', () => {
    const panel = new ReportPanel();
    panel.show('mix.obj', report);
    expect(classesRow(panel)).toBe('unknown 3');
    panel.show('mix.obj', report, stats.tubes);
    expect(classesRow(panel)).toBe('closed-tip 2, card 1');
  });
});

describe.skipIf(!ready)("validation report: the file's own warnings", () => {
  let removeDom: () => void;
  beforeAll(() => { removeDom = installFakeDom(); });
  afterAll(() => removeDom?.());

  // An ASCII PLY whose last element is named `<b>` + an invalid UTF-8 byte, with two lines past its stated count.
  const head = 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n' +
    'element face 1\nproperty list uchar int vertex_indices\nelement <b>';
  const tail = ' 1\nproperty uchar k\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n7\nextra 1\nextra 2\n';
  const bytes = new Uint8Array([...new TextEncoder().encode(head), 0xff, ...new TextEncoder().encode(tail)]);
  const expected = "ignored 2 lines of data past the header's counts (element <b>\\xFF 1, header line 9; first: line 17)";

  it('reach the report (the byte escaped) and are listed first, as text', async () => {
    const { loadCoreNode } = await import('../../web/core/loadCoreNode');
    const session = new CoreSession(await loadCoreNode());
    session.loadMesh(bytes, 'ply');
    const report = session.report();
    session.dispose();
    expect(report.warnings).toEqual([expected]);
    const panel = new ReportPanel();
    panel.show('odd.ply', report);
    const box = (panel.dom as unknown as FakeElement).all().find((e) => e.className === 'report-warnings');
    if (!box) throw new Error('no warnings box');
    const tubeWarnings = report.tubes.reduce((a, t) => a + t.warnings.length, 0);
    expect(box.children[0].textContent).toBe(`Warnings (${1 + tubeWarnings})`);
    const first = box.children[1].children[0];
    expect(first.className).toBe('mesh-warning');
    expect(first.textContent).toBe(`file: ${expected}`);
    expect(first.children).toEqual([]); // the name is text, never markup
    expect(box.open).toBe(true);
  });

  it('none: no warnings box for a clean file', () => {
    const panel = new ReportPanel();
    panel.show('clean.obj', { clean: {} as ValidationReport['clean'], tubes: [], warnings: [] });
    expect((panel.dom as unknown as FakeElement).all().some((e) => e.className === 'report-warnings')).toBe(false);
  });
});
