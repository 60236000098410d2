// Loads the web build's ES-module embind bundle (casevac.mjs + casevac.wasm) in node 20.
// Emscripten 3.1.6's ES6 output expects CommonJS globals under node and would fetch() the wasm
// from a file path, so the globals are provided and the wasm bytes handed over directly.
import { createRequire } from 'node:module';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

export const webDir = process.env.CASEVAC_WEB_DIR;
export const assetsDir = process.env.CASEVAC_ASSETS_DIR;

export async function loadCasevac() {
  if (!webDir) throw new Error('CASEVAC_WEB_DIR is not set (run through ctest)');
  globalThis.require = createRequire(import.meta.url);
  globalThis.__dirname = webDir;
  const { default: createCasevac } = await import(pathToFileURL(path.join(webDir, 'casevac.mjs')));
  return createCasevac({ wasmBinary: readFileSync(path.join(webDir, 'casevac.wasm')) });
}

/// A new Session of the module whose calls return plain values or throw (web/static/replies.mjs).
export async function newSession(casevac) {
  const { sessionApi } = await import(pathToFileURL(path.join(webDir, 'replies.mjs')));
  return sessionApi(new casevac.Session());
}

/// The module's reply helpers (web/static/replies.mjs).
export async function moduleHelpers() {
  return import(pathToFileURL(path.join(webDir, 'replies.mjs')));
}

export function scenarioText(name) {
  return readFileSync(path.join(assetsDir, 'scenarios', `${name}.json`), 'utf8');
}

/// The methods of `registry` (Session.registryJson's) that read `param`, as the core's errors list
/// them: "a, b or c".
export function methodsReading(registry, param) {
  const names = registry.methods.filter((m) => m.params.includes(param)).map((m) => m.name);
  return names.length < 2 ? names.join('') : `${names.slice(0, -1).join(', ')} or ${names.at(-1)}`;
}
