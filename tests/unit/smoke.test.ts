// The wasm module builds, loads in Node from its bytes, and exposes the pipeline binding.
import { existsSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { describe, expect, it } from 'vitest';
import { loadCoreNode } from '../../web/core/loadCoreNode';

// Keyed on the binding's source, not on the build: once embind.cpp exists, a missing or broken build fails here.
const hasBinding = existsSync(fileURLToPath(new URL('../../wasm/bindings/embind.cpp', import.meta.url)));

describe.skipIf(!hasBinding)('wasm core', () => {
  it('loads in Node and exports a Pipeline constructor', async () => {
    const core = await loadCoreNode();
    expect(typeof core).toBe('object');
    expect(typeof core.Pipeline).toBe('function');
  });

  it('gives each load its own instance', async () => {
    const [a, b] = await Promise.all([loadCoreNode(), loadCoreNode()]);
    expect(a).not.toBe(b);
    expect(a.Pipeline).not.toBe(b.Pipeline);
  });
});
