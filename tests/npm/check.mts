// Type-checked by npm_package.test.mjs with tsc (Debian's node-typescript) in the scratch project
// that installed the package: the declarations resolve through package.json's "exports" and
// "types", and describe the module (each @ts-expect-error must be an error, or tsc fails).
import createCasevac, { type OptimumSummary, type Reply, type Snapshot } from 'casevac';

const casevac = await createCasevac();
const session = new casevac.Session();
const loaded: Reply<null> = session.load('{}');
const optimum: OptimumSummary | null = session.optimum().value;
const snapshot: Snapshot | null = session.snapshot().value;
const names: string[] = [];
const shipped = casevac.Session.shippedScenarios().value;
if (shipped) for (let i = 0; i < shipped.size(); ++i) names.push(shipped.get(i) ?? '');
const limit: number = casevac.Session.inputLimits().scenarioBytes;
// @ts-expect-error: an action is a number
session.step('up');
// @ts-expect-error: no such function
session.solve();
// @ts-expect-error: a reply's value may be null
const states: number = session.exactStates().value;
export { loaded, optimum, snapshot, names, limit, states };
session.delete();
