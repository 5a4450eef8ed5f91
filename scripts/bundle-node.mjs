// One job: bundle a TypeScript entry (and the web/ modules it imports) into one ES module for Node 20 with Vite's
// SSR build, so it runs without tsx's loader (its transpiling, and the hooks thread it keeps: about 30 MB of RSS).
// Packages stay imports from node_modules. Used by scripts/build-cli.mjs (the CLI) and wasm/bench/bench-wasm.mjs.
// outDir must be two levels below the root, like web/core/, so relative URLs (loadCoreNode's '../../build/wasm/',
// the bench's '../../') resolve to the same files from the bundle as from the source.
import { relative } from 'node:path';
import { fileURLToPath } from 'node:url';
import { build } from 'vite';

export const root = fileURLToPath(new URL('..', import.meta.url));

/**
 * Bundle `entry` (relative to the root) into `${outDir}/${fileName}`; emptyOutDir clears outDir first. Returns the
 * repository sources the bundle was made from (relative, sorted), which must include the entry.
 */
export async function bundleForNode({ entry, outDir, fileName, emptyOutDir }) {
  const result = await build({
    configFile: false,
    root,
    publicDir: false,
    logLevel: 'warn',
    build: {
      ssr: entry,
      outDir: `${root}${outDir}`,
      emptyOutDir,
      target: 'node20',
      minify: false,
      rollupOptions: { output: { format: 'es', entryFileNames: fileName } },
    },
  });
  const outputs = (Array.isArray(result) ? result : [result]).flatMap((r) => r.output ?? []);
  const inputs = [...new Set(outputs.flatMap((chunk) => Object.keys(chunk.modules ?? {})))]
    .filter((id) => id.startsWith(root) && !id.includes('/node_modules/'))
    .map((id) => relative(root, id))
    .sort();
  if (!inputs.includes(entry)) throw new Error(`bundle-node: the bundle of ${entry} does not list it`);
  return inputs;
}
