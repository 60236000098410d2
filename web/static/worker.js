// The WebAssembly module lives here, off the page's main thread. Messages: {id, cmd, args}; every
// reply carries the same id: {id, progress} any number of times for long jobs (training,
// replications), then {id, done: true, ...result}. 'cancel' stops the running long job at its next
// slice. Commands run one at a time in arrival order. One Session per view ('main', 'side-0'...).
import createCasevac from './casevac.mjs';

const ready = createCasevac();
let Module = null;
const sessions = new Map();
let queue = Promise.resolve();
let cancelled = false;

function session(view = 'main') {
  let s = sessions.get(view);
  if (!s) {
    s = new Module.Session();
    sessions.set(view, s);
  }
  return s;
}

const nextTurn = () => new Promise((resolve) => setTimeout(resolve, 0));
const errorOrUndefined = (message) => message || undefined;

function overlays(s, steps) {
  return {
    actionValues: s.actionValues(),
    forecast: s.forecast(steps),
    plannedPath: s.plannedPath(),
    transitions: s.transitions(),
    visits: s.visits(),
  };
}

// The setting of a view: scenario JSON, adversary override, method and parameters, seed.
function configure(s, { json, adversary, method, params, seed }) {
  if (json !== undefined) {
    const error = s.load(json);
    if (error) return { error };
  }
  const error = s.setAdversary(adversary) || s.setMethod(method, params) || s.reset(String(seed));
  if (error) return { error };
  return { scenario: JSON.parse(s.scenarioJson()), snapshot: s.snapshot() };
}

const commands = {
  hello: () => ({ methods: Module.Session.methods() }),
  validate: ({ json }) => ({ error: errorOrUndefined(Module.Session.validate(json)) }),
  // A scenario file as the editor needs it (territories as explicit cells), or the error.
  normalize: ({ json }) => {
    const s = session('editor');
    const error = s.load(json);
    return error ? { error } : { json: s.scenarioJson() };
  },
  configure: (args) => configure(session(args.view), args),
  newGame: ({ view }) => {
    session(view).newGame();
    return { snapshot: session(view).snapshot() };
  },
  step: ({ view, action }) => {
    const s = session(view);
    return { error: errorOrUndefined(s.step(action)), snapshot: s.snapshot() };
  },
  // One lockstep tick of several views: each ongoing game plays its method's move.
  stepAll: ({ views }) => ({
    snapshots: views.map((view) => {
      const s = session(view);
      if (s.snapshot().status === 'ongoing') s.step(-1);
      return s.snapshot();
    }),
  }),
  snapshot: ({ view }) => ({ snapshot: session(view).snapshot() }),
  overlays: ({ view, steps }) => overlays(session(view), steps),
  optimum: ({ view }) => session(view).optimum(),
  evaluation: ({ view }) => ({ evaluation: session(view).evaluation() }),
  replicationSeed: ({ view, index }) => ({ seed: session(view).replicationSeed(index) }),
  networkJson: ({ view }) => session(view).networkJson(),
  loadNetwork: ({ view, json }) => ({ error: errorOrUndefined(session(view).loadNetwork(json)) }),
  dispose: ({ view }) => {
    sessions.get(view)?.delete();
    sessions.delete(view);
    return {};
  },

  // Trains in slices of about 30 ms, reporting each slice's episodes.
  async train({ view }, progress) {
    const s = session(view);
    let slice = 1;
    for (;;) {
      const started = performance.now();
      const episodes = s.train(slice);
      if (episodes.error) return { error: episodes.error };
      progress({ episodes });
      if (episodes.epochsDone >= episodes.epochs) return { epochsDone: episodes.epochsDone };
      const elapsed = performance.now() - started;
      slice = elapsed < 15 ? Math.min(slice * 2, 4096) : elapsed > 60 ? Math.max(1, slice >> 1) : slice;
      await nextTurn();
      if (cancelled) return { cancelled: true, epochsDone: episodes.epochsDone };
    }
  },

  // Runs `count` more replications, reporting each unit and the summary so far.
  async replicate({ view, count }, progress) {
    const s = session(view);
    for (let i = 0; i < count; ++i) {
      const unit = s.replicateNext();
      if (unit.error) return { error: unit.error };
      progress({ unit, summary: s.replicationSummary() });
      await nextTurn();
      if (cancelled) return { cancelled: true, summary: s.replicationSummary() };
    }
    return { summary: s.replicationSummary() };
  },
};

async function run({ id, cmd, args }) {
  const handler = commands[cmd];
  if (!handler) {
    self.postMessage({ id, done: true, error: `unknown command '${cmd}'` });
    return;
  }
  cancelled = false;
  try {
    const reply = await handler(args ?? {}, (progress) => self.postMessage({ id, progress }));
    self.postMessage({ id, done: true, ...reply });
  } catch (error) {
    self.postMessage({ id, done: true, error: `internal error in '${cmd}': ${error}` });
  }
}

self.onmessage = ({ data }) => {
  if (data.cmd === 'cancel') {
    cancelled = true;
    self.postMessage({ id: data.id, done: true });
    return;
  }
  queue = queue.then(async () => {
    Module ??= await ready;
    await run(data);
  });
};
