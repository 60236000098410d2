// The comparison `casevac compare` makes, for one scenario and adversary keyword, as the page's
// Compare panel runs it: its units (run in the worker; the node tests run the same generator
// against the native CLI's units), and its columns as the core reads them to compute the rows
// (core/casevac/methods/comparison.h: the CLI's rows, computed by the same code). No DOM here.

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

/// The columns ({units: [{unit, seconds}]}) as the core reads them (Session.comparisonRows):
/// each column's units, and the exact optimum of its game (its units', none for a column
/// without units).
export function comparisonColumns(columns) {
  return JSON.stringify(columns.map((c) => ({
    units: c.units.map(({ unit, seconds }) => ({ unit, seconds })),
    optimum: c.units.find((u) => u.unit.optimum !== null)?.unit.optimum ?? null,
  })));
}
