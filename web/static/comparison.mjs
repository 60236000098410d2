// The comparison `casevac compare` makes, for one scenario and adversary keyword, as the page's
// Compare panel runs it: its units (run in the worker; the node tests run the same generator
// against the native CLI's units) and its table rows (native/replicate/table_compare.cpp's rows:
// a unit's return is its final policy's exact expected return where it was scored, else its own
// reward; regret is against the exact optimum, or the best row's mean return where the game has
// none). No DOM here.

/// Yields, column by column, each unit of `session` (a sessionApi Session) as it ends, {column,
/// unit, seconds}. A column is a run request (request.mjs) of a method under a profile alone, as
/// `casevac compare` builds its methods, its seed the comparison's root seed: unit i is seeded as
/// `casevac compare --seed` seeds it (`Session` is the module's class). A column whose method
/// refuses the scenario (as the CLI's: when it is built or asked for the optimum its units are
/// scored against) yields {column, refused: the core's message}.
export function* comparisonUnits(Session, unwrap, session, { json, columns, units }) {
  for (const [column, request] of columns.entries()) {
    try {
      session.configure(JSON.stringify(request), json);
      session.unitOptimum();
    } catch (error) {
      yield { column, refused: error.message };
      continue;
    }
    // `casevac compare` keys a column by the scenario's own name.
    const { name } = JSON.parse(session.scenarioJson());
    const key = JSON.stringify({ ...request, scenario: name });
    for (let i = 0; i < units; ++i) {
      const unitSeed = unwrap(Session.compareUnitSeed(key, i));
      const started = performance.now();
      const unit = session.runUnit(unitSeed);
      yield { column, unit, seconds: (performance.now() - started) / 1000 };
    }
  }
}

/// A unit's return: its final policy's exact expected return where it was scored, else its reward.
export const unitReturn = (unit) => (unit.policy ? unit.policy.expected_return : unit.reward);

const mean = (values) => {
  const known = values.filter((v) => v !== null && v !== undefined);
  return known.length ? known.reduce((a, b) => a + b, 0) / known.length : null;
};
const largest = (values) => {
  const known = values.filter((v) => v !== null && v !== undefined);
  return known.length ? Math.max(...known) : null;
};
const times = (x, k) => (x === null ? null : x * k);

/// The table rows of `columns` ({label, units: [{unit, seconds}], refused}): per row the
/// counts, means and regret; `exact` says whether regret is against the exact optimum.
export function comparisonRows(columns) {
  const rows = columns.map((c) => {
    const units = c.units.map((u) => u.unit);
    const outcomes = {};
    for (const u of units) outcomes[u.outcome] = (outcomes[u.outcome] ?? 0) + 1;
    return {
      label: c.label, method: c.method, refused: c.refused ?? null,
      units: units.length,
      successes: units.filter((u) => u.success).length,
      successProbability: mean(units.map((u) => u.policy?.success_probability ?? null)),
      meanReturn: mean(units.map(unitReturn)),
      optimumRegret: mean(units.map((u) => (u.optimum === null || unitReturn(u) === null ? null : u.optimum - unitReturn(u)))),
      trainingGames: mean(units.map((u) => u.training_games)),
      steps: mean(units.map((u) => u.steps)),
      seconds: mean(c.units.map((u) => u.seconds)),
      decisionMs: times(mean(units.map((u) => u.decision_seconds_mean)), 1000),
      worstDecisionMs: times(largest(units.map((u) => u.decision_seconds_max)), 1000),
      outcomes,
    };
  });
  const exact = rows.some((r) => r.optimumRegret !== null);
  const best = largest(rows.map((r) => r.meanReturn));
  for (const r of rows) {
    r.regret = exact ? r.optimumRegret : (r.meanReturn === null ? null : best - r.meanReturn);
  }
  return { rows, exact };
}
