// The casevac npm package's entry point: createCasevac() instantiates the embind module
// (casevac.mjs + casevac.wasm, built by web/CMakeLists.txt). In node, Emscripten 3.1.6's ES6
// output expects the CommonJS globals `require` and `__dirname` and would fetch() the wasm from a
// file path, so those globals are provided (when absent) and the wasm bytes handed over; in a
// browser or worker the module fetches casevac.wasm beside itself.
import createModule from './casevac.mjs';

const inNode = typeof process === 'object' && typeof process.versions?.node === 'string';

export default async function createCasevac(options = {}) {
  if (!inNode) return createModule(options);
  const { createRequire } = await import('node:module');
  const { readFile } = await import('node:fs/promises');
  const { fileURLToPath } = await import('node:url');
  globalThis.require ??= createRequire(import.meta.url);
  globalThis.__dirname ??= fileURLToPath(new URL('.', import.meta.url));
  const wasmBinary = options.wasmBinary ?? await readFile(new URL('./casevac.wasm', import.meta.url));
  return createModule({ ...options, wasmBinary });
}
