#!/usr/bin/env node
// `npx hairtubes …`: the CLI on Node 20. It runs the bundle scripts/build-cli.mjs made (build/cli/main.mjs) while
// that is newer than every source it was built from, else the TypeScript itself through tsx's loader (no build
// step needed; half a second slower to start).
import { readFileSync, statSync } from 'node:fs';

const bundle = new URL('../build/cli/main.mjs', import.meta.url);

function bundleIsCurrent() {
  try {
    const built = statSync(bundle).mtimeMs;
    const inputs = JSON.parse(readFileSync(new URL('../build/cli/inputs.json', import.meta.url), 'utf8'));
    return inputs.length > 0 && inputs.every((file) => statSync(new URL(`../${file}`, import.meta.url)).mtimeMs <= built);
  } catch {
    return false; // no bundle, or a source it was built from is gone
  }
}

if (bundleIsCurrent()) {
  await import(bundle.href);
} else {
  const { register } = await import('tsx/esm/api');
  register();
  await import('./main.ts');
}
