// The WebAssembly module lives here, off the page's main thread. Messages: {id, cmd, args};
// every reply carries the same id.
import createCasevac from './casevac.mjs';

const ready = createCasevac();
let session = null;

const commands = {
  load({ json }) {
    const error = session.load(json);
    return error ? { error } : { scenario: JSON.parse(session.scenarioJson()), snapshot: session.snapshot() };
  },
  reset({ seed }) {
    session.reset(seed);
    return { snapshot: session.snapshot() };
  },
  step({ action }) {
    const error = session.step(action);
    return { error: error || undefined, snapshot: session.snapshot() };
  },
  optimum() {
    return session.optimum();
  },
};

self.onmessage = async ({ data }) => {
  const module = await ready;
  if (session === null) session = new module.Session();
  const { id, cmd, args } = data;
  const handler = commands[cmd];
  const reply = handler ? handler(args ?? {}) : { error: `unknown command '${cmd}'` };
  self.postMessage({ id, ...reply });
};
