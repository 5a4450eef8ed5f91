// One version: package.json's. The wasm core reports it (CMake reads package.json and compiles it in), the CLI
// prints it, and package-lock.json carries the same. The app shows it too (web/main.ts imports package.json).
import { spawnSync } from 'node:child_process';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { describe, expect, it } from 'vitest';
import { loadCoreNode } from '../../web/core/loadCoreNode';

const root = fileURLToPath(new URL('../../', import.meta.url));
const readJson = (name: string) => JSON.parse(readFileSync(join(root, name), 'utf8'));
const version: string = readJson('package.json').version;

describe('one version', () => {
  it('package.json has a semver version', () => {
    expect(version).toMatch(/^\d+\.\d+\.\d+(?:-[0-9A-Za-z.-]+)?$/);
  });

  it('the wasm core reports package.json\'s version', async () => {
    const core = await loadCoreNode();
    expect(core.version()).toBe(version);
  });

  it('the CLI prints it: hairtubes --version and hairtubes version', { timeout: 120_000 }, () => {
    for (const arg of ['--version', 'version']) {
      const r = spawnSync(process.execPath, [join(root, 'cli/bin.mjs'), arg], { cwd: root, encoding: 'utf8' });
      expect(r.stderr).toBe('');
      expect(r.stdout).toBe(`hairtubes ${version}\n`);
      expect(r.status).toBe(0);
    }
  });

  it('package-lock.json carries the same version (top level and the root package)', () => {
    const lock = readJson('package-lock.json');
    expect(lock.version).toBe(version);
    expect(lock.packages[''].version).toBe(version);
  });
});
