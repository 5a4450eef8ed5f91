// Bundles the CLI (cli/main.ts and the web/ modules it imports) into build/cli/main.mjs, which cli/bin.mjs runs
// while it is newer than every source listed in build/cli/inputs.json. Through tsx's loader each CLI start spent
// about half a second transpiling (1.05 s → 0.56 s for a trivial groom), and the test suites start the CLI a few
// hundred times. The bundling itself: scripts/bundle-node.mjs.
// Usage: node scripts/build-cli.mjs   (scripts/setup.sh runs it)
import { mkdirSync, writeFileSync } from 'node:fs';
import { bundleForNode, root } from './bundle-node.mjs';

const outDir = `${root}build/cli`;
const inputs = await bundleForNode({ entry: 'cli/main.ts', outDir: 'build/cli', fileName: 'main.mjs', emptyOutDir: true });
mkdirSync(outDir, { recursive: true });
writeFileSync(`${outDir}/inputs.json`, `${JSON.stringify(inputs, null, 1)}\n`);
