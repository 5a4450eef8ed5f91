import { fileURLToPath } from 'node:url';
import { defineConfig } from 'vite';

const root = fileURLToPath(new URL('.', import.meta.url));

// The app lives in web/; it imports the wasm glue from ../build/wasm (hairtubes.mjs, and hairtubes.wasm via ?url),
// so the dev server must be allowed to serve the whole repository.
export default defineConfig({
  root: 'web',
  publicDir: '../public',
  build: {
    outDir: '../dist',
    emptyOutDir: true,
    target: 'es2022',
  },
  server: {
    port: 5173,
    fs: { allow: [root] },
  },
  worker: {
    format: 'es',
  },
});
