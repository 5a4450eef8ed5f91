// `hairtubes params` and the parameter flags: both come from the core's schema, so every key is a flag with no CLI
// code of its own, and a flag gives the same strands as the same key in a --style file.
import { spawnSync } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { afterAll, describe, expect, it, vi } from 'vitest';
import { CORE_SCHEMA } from '../../web/core/coreSchema';
import { flagName, paramsMarkdownTable } from '../../web/core/paramsDoc';
import { paramFlagSpecs, patchFromFlags } from '../../cli/paramFlags';
import { parseArgs, UsageError } from '../../cli/args';

const root = fileURLToPath(new URL('../../', import.meta.url));
const fx = (name: string) => join(root, 'build/fixtures', name);
const tmp = mkdtempSync(join(tmpdir(), 'hairtubes-cli-params-'));
afterAll(() => rmSync(tmp, { recursive: true, force: true }));
vi.setConfig({ testTimeout: 180_000 });

function cli(...args: string[]) {
  const r = spawnSync(process.execPath, [join(root, 'cli/bin.mjs'), ...args], { cwd: root, encoding: 'utf8', maxBuffer: 64 * 1024 * 1024 });
  return { code: r.status, stdout: r.stdout, stderr: r.stderr };
}

describe('hairtubes params', () => {
  it('--json lists every parameter with key, type, default, stage and (where one applies) a range or options', () => {
    const r = cli('params', '--json');
    expect(r.code).toBe(0);
    const doc = JSON.parse(r.stdout) as { params: Array<Record<string, unknown>> };
    expect(doc.params.map((p) => p.key)).toEqual(CORE_SCHEMA.params.map((p) => p.key));
    for (const p of doc.params) {
      expect(p, String(p.key)).toHaveProperty('type');
      expect(p, String(p.key)).toHaveProperty('default');
      expect(p, String(p.key)).toHaveProperty('stage');
      if (['number', 'integer', 'integerOrAuto'].includes(p.type as string)) {
        expect(typeof p.min, String(p.key)).toBe('number');
        expect(typeof p.max, String(p.key)).toBe('number');
      }
      if (p.type === 'enum') expect(Array.isArray(p.options), String(p.key)).toBe(true);
    }
    const frizz = doc.params.find((p) => p.key === 'frizz.amplitude')!;
    expect(frizz).toMatchObject({ type: 'number', default: 0, min: 0, max: 4, stage: 'style' });
  });

  it('--markdown prints the README table; plain prints one block per flag', () => {
    expect(cli('params', '--markdown').stdout).toBe(paramsMarkdownTable(CORE_SCHEMA));
    const text = cli('params').stdout;
    for (const spec of CORE_SCHEMA.params) expect(text).toContain(`--${flagName(spec.key)}  (${spec.key}, ${spec.type})`);
  });

  it('groom --help lists a flag for every key', () => {
    const r = cli('groom', '--help');
    expect(r.code).toBe(0);
    for (const spec of CORE_SCHEMA.params) expect(r.stdout).toContain(`--${flagName(spec.key)}`);
  });
});

describe('parameter flags', () => {
  const specs = paramFlagSpecs(CORE_SCHEMA);
  const patchOf = (...argv: string[]) => patchFromFlags(CORE_SCHEMA, parseArgs(argv, specs, 'groom'), 'groom');

  it('every key is a flag: kebab case, dotted keys joined by a dash', () => {
    expect(Object.keys(specs)).toHaveLength(CORE_SCHEMA.params.length);
    expect(specs).toHaveProperty('hairs-per-tube');
    expect(specs).toHaveProperty('frizz-amplitude');
    expect(specs).toHaveProperty('fracture-tube-cells');
    expect(specs).toHaveProperty('smoothing-iterations');
  });

  it('reads each value by its key\'s type into a nested patch', () => {
    expect(patchOf('--hairs-per-tube', '200', '--isolines', 'auto', '--spacing', 'isovalue', '--frizz-amplitude', '0.25',
      '--fracture-enabled', '--project=false', '--density', '{"keys": [[0, 1], [1, 0.5]]}', '--flip', '[2, 0]')).toEqual({
      hairsPerTube: 200, isolines: 'auto', spacing: 'isovalue', frizz: { amplitude: 0.25 }, fracture: { enabled: true },
      project: false, density: { keys: [[0, 1], [1, 0.5]] }, flip: [2, 0],
    });
  });

  it('refuses a value of the wrong kind with a usage error naming the flag', () => {
    expect(() => patchOf('--hairs-per-tube', 'many')).toThrow(UsageError);
    expect(() => patchOf('--hairs-per-tube', 'many')).toThrow("--hairs-per-tube expects an integer, got 'many'");
    expect(() => patchOf('--spacing', 'even')).toThrow(/--spacing expects one of arclength, isovalue, got 'even'/);
    expect(() => patchOf('--project=maybe')).toThrow(/--project expects true or false/);
    expect(() => patchOf('--density', '[oops')).toThrow(/--density expects a ramp as JSON/);
  });

  it('a style key as a flag gives the strands of the same key in a --style file, and the core names a bad range', () => {
    const style = join(tmp, 'frizz.json');
    writeFileSync(style, JSON.stringify({ frizz: { amplitude: 0.2, frequency: 3 }, hairsPerTube: 60 }));
    const viaFile = cli('groom', fx('tube_quads.obj'), '--style', style, '--stats');
    const viaFlags = cli('groom', fx('tube_quads.obj'), '--frizz-amplitude', '0.2', '--frizz-frequency', '3', '--hairs-per-tube', '60', '--stats');
    expect(viaFile.code).toBe(0);
    expect(viaFlags.code).toBe(0);
    expect(JSON.parse(viaFlags.stdout).checksum).toBe(JSON.parse(viaFile.stdout).checksum);
    const bad = cli('groom', fx('tube_quads.obj'), '--frizz-amplitude', '9');
    expect(bad.code).toBe(2);
    expect(bad.stderr).toContain('parameter "frizz.amplitude": must be between 0 and 4');
  });
});
