// The WebAssembly module lives here, off the page's main thread. Messages: {id, cmd, args}; every
// reply carries the same id: {id, progress} any number of times for long jobs (training,
// replications, the comparison), then {id, done: true, ...result}, with {error} when the core
// refused (its one-line message). 'cancel' stops the running long job at its next slice. Commands
// run one at a time in arrival order. One Session per view ('main', 'side-0', 'compare'...).
import createCasevac from './casevac.mjs';
import { sessionApi, unwrap } from './replies.mjs';
import { comparisonColumns, comparisonUnits } from './comparison.mjs';

const ready = createCasevac();
let Module = null;
const sessions = new Map();
let queue = Promise.resolve();
let cancelled = false;

/// The view's session, as an object whose methods return plain values or throw.
function session(view = 'main') {
  let s = sessions.get(view);
  if (!s) {
    s = sessionApi(new Module.Session());
    sessions.set(view, s);
  }
  return s;
}

const nextTurn = () => new Promise((resolve) => setTimeout(resolve, 0));

/// fn()'s result, or {error} with the message it threw.
function attempt(fn) {
  try {
    return fn();
  } catch (error) {
    return { error: error.message };
  }
}

function overlays(s, steps) {
  return {
    actionValues: attempt(() => s.actionValues()),
    forecast: s.forecast(steps),
    plannedPath: s.plannedPath(),
    transitions: s.transitions(),
    visits: s.visits(),
  };
}

// The setting of a view: the run request (request.mjs) on the scenario JSON, a new trial with its
// seed; with the values a field left empty stands for (the profile's own), by parameter name.
function configure(s, { request, json }) {
  s.configure(JSON.stringify(request), json);
  return {
    scenario: JSON.parse(s.scenarioJson()), snapshot: s.snapshot(),
    defaults: { epochs: s.defaultEpochs(), phi: s.defaultPhi() },
  };
}

function dispose(view) {
  sessions.get(view)?.delete();
  sessions.delete(view);
}

const commands = {
  // What the page is built from: the registry (menus, fields, help), the shipped scenarios' names
  // and the upload limits.
  hello: () => ({
    registry: JSON.parse(unwrap(Module.Session.registryJson())),
    scenarios: unwrap(Module.Session.shippedScenarios()),
    limits: Module.Session.inputLimits(),
  }),
  validate: ({ json }) => attempt(() => (unwrap(Module.Session.validate(json)), {})),
  // The run of a share link, checked by the core: {run: {fields}, custom_json, trained (epochs),
  // t, moves}, or null for an empty hash.
  decodeHash: ({ hash }) => {
    const shared = unwrap(Module.Session.parseShareHash(hash));
    return { shared: shared === null ? null : JSON.parse(shared) };
  },
  // The link's hash of a shared run (decodeHash's form), and a request's `casevac run` line.
  shareHash: ({ shared }) => ({ hash: unwrap(Module.Session.shareHash(JSON.stringify(shared))) }),
  commandLine: ({ request, file }) => ({ line: unwrap(Module.Session.commandLine(JSON.stringify(request), file)) }),
  // A scenario file as the editor needs it (territories as explicit cells), or the error.
  normalize: ({ json }) => {
    const s = session('editor');
    s.load(json);
    return { json: s.scenarioJson() };
  },
  configure: (args) => configure(session(args.view), args),
  newGame: ({ view }) => {
    session(view).newGame();
    return { snapshot: session(view).snapshot() };
  },
  step: ({ view, action }) => {
    const s = session(view);
    return { ...attempt(() => (s.step(action), {})), snapshot: s.snapshot() };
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
  optimum: ({ view }) => attempt(() => session(view).optimum()),
  evaluation: ({ view }) => ({ evaluation: attempt(() => session(view).evaluation()) }),
  replicationSeed: ({ view, index }) => ({ seed: session(view).replicationSeed(index) }),
  networkJson: ({ view }) => ({ json: session(view).networkJson() }),
  loadNetwork: ({ view, json }) => (session(view).loadNetwork(json), {}),
  dispose: ({ view }) => (dispose(view), {}),

  // Trains in slices of about 30 ms, reporting each slice ({episodes, epochs, epochsDone}), to
  // the trial's budget or to `until` epochs.
  async train({ view, until }, progress) {
    const s = session(view);
    let size = 1;
    for (;;) {
      const started = performance.now();
      const { epochs, epochsDone } = s.snapshot();
      const slice = s.train(Math.min(size, (until ?? epochs) - epochsDone));
      progress({ slice });
      if (slice.epochsDone >= Math.min(slice.epochs, until ?? slice.epochs)) return { epochsDone: slice.epochsDone };
      const elapsed = performance.now() - started;
      size = elapsed < 15 ? Math.min(size * 2, 4096) : elapsed > 60 ? Math.max(1, size >> 1) : size;
      await nextTurn();
      if (cancelled) return { cancelled: true, epochsDone: slice.epochsDone };
    }
  },

  // Runs `count` more replications, reporting each unit and the summary so far.
  async replicate({ view, count }, progress) {
    const s = session(view);
    for (let i = 0; i < count; ++i) {
      const unit = s.replicateNext();
      progress({ unit, summary: s.replicationSummary() });
      await nextTurn();
      if (cancelled) return { cancelled: true, summary: s.replicationSummary() };
    }
    return { summary: s.replicationSummary() };
  },

  // `casevac compare` for one scenario and adversary keyword (comparison.mjs): each unit and
  // each refusal reported as it comes, with the comparison's rows so far (the core's, as the
  // CLI prints them).
  async compare(args, progress) {
    const columns = args.columns.map(() => ({ units: [] }));
    const rows = () => JSON.parse(unwrap(Module.Session.comparisonRows(comparisonColumns(columns))));
    try {
      for (const report of comparisonUnits(Module.Session, unwrap, session('compare'), args)) {
        if (report.unit) columns[report.column].units.push({ unit: report.unit, seconds: report.seconds });
        progress({ ...report, rows: rows() });
        await nextTurn();
        if (cancelled) return { cancelled: true, rows: rows() };
      }
      return { rows: rows() };
    } finally {
      dispose('compare');
    }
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
    self.postMessage({ id, done: true, error: error.message });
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
