// Loads the WebAssembly core in Node (Vitest, the CLI, the wasm bench).
// The Emscripten glue is built for web and worker only: in Node it can neither find its own directory (no
// __dirname in an ES module) nor fetch a file:// URL, so we read the .wasm bytes ourselves and hand them over as
// `wasmBinary`; the glue then fetches nothing.
import { readFile } from 'node:fs/promises';
import { fileURLToPath, pathToFileURL } from 'node:url';
import type { HairtubesCore } from '../../wasm/bindings/hairtubes';

// The module's API is typed by hand beside the embind glue.
export type { HairtubesCore };

/** The directory holding hairtubes.mjs and hairtubes.wasm: build/wasm at the repository root. */
const defaultBuildDir = new URL('../../build/wasm/', import.meta.url);

type Factory = (options: { wasmBinary: Uint8Array }) => Promise<unknown>;

/**
 * Instantiates a fresh core. Each call returns an independent module (its own heap), so a test or a CLI run that
 * hits a wasm abort can simply load another one.
 * @param buildDir where hairtubes.mjs and hairtubes.wasm live (a file: URL or a path); defaults to build/wasm.
 */
export async function loadCoreNode(buildDir: URL | string = defaultBuildDir): Promise<HairtubesCore> {
  const dir = typeof buildDir === 'string' ? pathToFileURL(buildDir.endsWith('/') ? buildDir : `${buildDir}/`) : buildDir;
  const gluePath = fileURLToPath(new URL('hairtubes.mjs', dir));
  const wasmPath = fileURLToPath(new URL('hairtubes.wasm', dir));
  let wasmBinary: Uint8Array;
  try {
    wasmBinary = await readFile(wasmPath);
  } catch (cause) {
    throw new Error(`hairtubes: cannot read ${wasmPath}; build it with "npm run setup"`, { cause });
  }
  const glue = (await import(/* @vite-ignore */ pathToFileURL(gluePath).href)) as { default: Factory };
  return (await glue.default({ wasmBinary })) as HairtubesCore;
}
