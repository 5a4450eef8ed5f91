// Loads the WebAssembly core in the browser (the app and its workers). Vite bundles the Emscripten glue and
// serves the .wasm as an asset; `locateFile` points the glue at that asset's URL.
import createHairtubesCore from '../../build/wasm/hairtubes.mjs';
import wasmUrl from '../../build/wasm/hairtubes.wasm?url';
import type { HairtubesCore } from '../../wasm/bindings/hairtubes';

export type { HairtubesCore };

/** Instantiates a fresh core (its own heap); after a wasm abort, throw the old one away and load another. */
export async function loadCoreBrowser(): Promise<HairtubesCore> {
  return (await createHairtubesCore({
    locateFile: (path: string, prefix: string) => (path.endsWith('.wasm') ? wasmUrl : prefix + path),
  })) as HairtubesCore;
}
