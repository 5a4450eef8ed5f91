#!/usr/bin/env node
// `node wasm/bench/bench-wasm.mjs [--json] [--tubes N] [--repeat K]` (npm run bench): run the TypeScript wasm bench on
// Node 20 through tsx's loader, as cli/bin.mjs does for the CLI.
import { register } from 'tsx/esm/api';

register();
await import('./benchWasm.ts');
