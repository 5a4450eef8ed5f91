#!/usr/bin/env node
// `node wasm/bench/bench-wasm.mjs [--json] [--tubes N] [--repeat K]` (npm run bench): bundle the TypeScript wasm
// bench (benchWasm.ts) into build/bench/benchWasm.mjs, then run that in a child Node, so the process whose time and
// peak memory it measures holds neither the bundler nor tsx's loader (whose hooks thread alone is about 30 MB of RSS).
import { spawnSync } from 'node:child_process';
import { bundleForNode, root } from '../../scripts/bundle-node.mjs';

await bundleForNode({ entry: 'wasm/bench/benchWasm.ts', outDir: 'build/bench', fileName: 'benchWasm.mjs', emptyOutDir: false });
const run = spawnSync(process.execPath, [`${root}build/bench/benchWasm.mjs`, ...process.argv.slice(2)], { stdio: 'inherit' });
if (run.error) throw run.error;
process.exitCode = run.status ?? 1;
