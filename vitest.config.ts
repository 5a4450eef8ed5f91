import { defineConfig } from 'vitest/config';

// Unit tests run in Node against the real wasm module (loaded by web/core/loadCoreNode.ts) and the TS modules.
export default defineConfig({
  test: {
    include: ['tests/unit/**/*.test.ts'],
    environment: 'node',
    testTimeout: 60000,
    hookTimeout: 60000,
  },
});
