// A suite that finds no tests fails: the commands of scripts/suites.sh (the ones npm test runs) with a filter that
// matches nothing exit non-zero, each for that reason. Guards against flags such as --passWithNoTests or
// ctest's --no-tests=ignore, which let a missing or misnamed suite read green.
import { spawn } from 'node:child_process';
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { describe, it } from 'vitest';

const root = fileURLToPath(new URL('../../', import.meta.url));

/** Run one suite as scripts/test.sh does, outside this vitest run (its variables would leak into the child). */
function suite(name: string, ...args: string[]): Promise<{ code: number | null; output: string }> {
  const env = Object.fromEntries(Object.entries(process.env).filter(([key]) => !key.startsWith('VITEST') && key !== 'HAIRTUBES_E2E_URL'));
  return new Promise((resolve, reject) => {
    const child = spawn('bash', [join(root, 'scripts/suites.sh'), name, ...args], { cwd: root, env });
    let output = '';
    child.stdout.on('data', (d: Buffer) => (output += d.toString()));
    child.stderr.on('data', (d: Buffer) => (output += d.toString()));
    child.on('error', reject);
    child.on('close', (code) => resolve({ code, output }));
  });
}

// Concurrent (so each case uses its own expect): each is mostly a child process starting up.
describe.concurrent('a suite that finds no tests fails', () => {
  it('native: ctest -R no_such_test', async ({ expect }) => {
    expect(existsSync(join(root, 'build/native/CTestTestfile.cmake')), 'build/native is configured (scripts/setup.sh)').toBe(true);
    const r = await suite('native', '-R', 'no_such_test');
    expect(r.output).toMatch(/No tests were found/);
    expect(r.code).not.toBe(0);
  });

  it('unit: vitest with a file filter that matches nothing', async ({ expect }) => {
    const r = await suite('unit', 'no_such_test_file');
    expect(r.output).toMatch(/No test files found/);
    expect(r.code).not.toBe(0);
  });

  it('e2e: vitest -c vitest.e2e.config.ts with a file filter that matches nothing', async ({ expect }) => {
    const r = await suite('e2e', 'no_such_test_file');
    expect(r.output).toMatch(/No test files found/);
    expect(r.code).not.toBe(0);
  });

  it('e2e: without the served app (no HAIRTUBES_E2E_URL) it fails, not skips', async ({ expect }) => {
    const r = await suite('e2e', 'app.e2e'); // one file is enough: both take the address from browser.ts's appUrl()
    expect(r.output).toContain('HAIRTUBES_E2E_URL is not set');
    expect(r.code).not.toBe(0);
  });

  it('an unknown suite name is a usage error', async ({ expect }) => {
    const r = await suite('nonsense');
    expect(r.output).toContain("unknown suite 'nonsense'");
    expect(r.code).toBe(2);
  });
});
