// The wasm module builds, loads in Node from its bytes, and exposes the pipeline binding.
import { describe, expect, it } from 'vitest';
import { loadCoreNode } from '../../web/core/loadCoreNode';

describe('wasm core', () => {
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
