// Bundles the CLI (cli/main.ts and the web/ modules it imports) into build/cli/main.mjs, which cli/bin.mjs runs
// while it is newer than every source listed in build/cli/inputs.json. Through tsx's loader each CLI start spent
// about half a second transpiling (1.05 s → 0.56 s for a trivial groom), and the test suites start the CLI a few
// hundred times. Packages stay imports from node_modules. build/cli/ is two levels deep, like web/core/, so
// loadCoreNode's '../../build/wasm/' resolves to the same directory from the bundle.
// Usage: node scripts/build-cli.mjs   (scripts/setup.sh runs it)
import { mkdirSync, writeFileSync } from 'node:fs';
import { relative } from 'node:path';
import { fileURLToPath } from 'node:url';
import { build } from 'vite';

const root = fileURLToPath(new URL('..', import.meta.url));
const outDir = `${root}build/cli`;
const result = await build({
  configFile: false,
  root,
  publicDir: false,
  logLevel: 'warn',
  build: {
    ssr: 'cli/main.ts',
    outDir,
    emptyOutDir: true,
    target: 'node20',
    minify: false,
    rollupOptions: { output: { format: 'es', entryFileNames: 'main.mjs' } },
  },
});
const outputs = (Array.isArray(result) ? result : [result]).flatMap((r) => r.output ?? []);
const inputs = [...new Set(outputs.flatMap((chunk) => Object.keys(chunk.modules ?? {})))]
  .filter((id) => id.startsWith(root) && !id.includes('/node_modules/'))
  .map((id) => relative(root, id))
  .sort();
if (inputs.length === 0 || !inputs.includes('cli/main.ts')) throw new Error('build-cli: the bundle lists no cli/main.ts');
mkdirSync(outDir, { recursive: true });
writeFileSync(`${outDir}/inputs.json`, `${JSON.stringify(inputs, null, 1)}\n`);
