import { defineConfig } from 'vitest/config';

// End-to-end tests: headless Chromium (playwright-core, /usr/bin/chromium, WebGL on SwiftShader) against the built
// app served by `vite preview`. Run through scripts/e2e.sh, which builds, serves on a free loopback port and sets
// HAIRTUBES_E2E_URL.
export default defineConfig({
  test: {
    include: ['tests/e2e/**/*.e2e.ts'],
    environment: 'node',
    testTimeout: 90000,
    hookTimeout: 90000,
    fileParallelism: false,
    maxWorkers: 1,
  },
});
