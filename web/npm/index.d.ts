// TypeScript declarations of the casevac WebAssembly module: the embind table of web/bindings.cpp
// (tests/npm/npm_package.test.mjs checks that the module's classes and the Session's functions are
// exactly the ones declared here). Every Session call returns a Reply: `error` is "" when the call
// worked and `value` holds the result (null for "none"), else `error` is the core's one-line
// message. Cells are [row, col]; actions 0-3 are up, right, down, left; 64-bit seeds travel as
// decimal strings; run requests, the registry and share links' runs as JSON text.

/** What every embind object has; delete() frees its C++ side. */
export interface Handle {
  clone(): this;
  delete(): void;
  deleteLater(): this;
  isDeleted(): boolean;
  isAliasOf(other: Handle): boolean;
}

/** A bound std::vector. */
export interface Vector<T> extends Handle {
  get(index: number): T | undefined;
  set(index: number, value: T): boolean;
  push_back(value: T): void;
  resize(size: number, value: T): void;
  size(): number;
}

export interface VectorClass<T> {
  new (): Vector<T>;
}

export interface Reply<T> {
  error: string;
  value: T | null;
}

/** [row, col] */
export type Cell = [number, number];
/** One value per action (up, right, down, left); NaN for an illegal move. */
export type ActionValuesOfCell = [number, number, number, number];

export interface Snapshot {
  size: number;
  t: number;
  score: number;
  status: string;
  message: string;
  agent: Cell;
  adversaries: Vector<Cell>;
  collected: boolean[];
  seed: string;
  method: string;
  epochs: number;
  epochsDone: number;
}

export interface TrainingEpisode {
  epoch: number;
  epsilon: number;
  steps: number;
  score: number;
  status: string;
}

export interface TrainingSlice {
  episodes: Vector<TrainingEpisode>;
  epochs: number;
  epochsDone: number;
}

export interface ActionValues {
  values: Vector<ActionValuesOfCell>;
  greedy: Vector<number>;
}

export interface PlannedStep {
  t: number;
  cell: Cell;
}

export interface TransitionView {
  territory: Vector<Cell>;
  estimated: Vector<Vector<number>>;
  truth: Vector<Vector<number>>;
  observations: number;
}

export interface PolicyEvaluation {
  expected_return: number;
  success_probability: number;
  reward_probability: number;
  termination_probability: number;
  always_terminates: boolean;
}

export interface OptimumSummary {
  expected_return: number;
  success_probability: number;
  states: number;
}

/** A unit's result; NaN for a number it does not have. */
export interface UnitOutcome {
  seed: string;
  success: boolean;
  outcome: string;
  reward: number;
  optimum: number;
  steps: number;
  training_games: number;
  policy: { success_probability: number; expected_return: number } | null;
  decision_seconds_mean: number;
  decision_seconds_max: number;
}

export interface UnitSummary {
  replications: number;
  successes: number;
  mean_reward: number;
  mean_regret: number;
}

export interface InputLimits {
  scenarioBytes: number;
  networkBytes: number;
  /** A scenario's grid sizes (minSize..maxSize) and its most rewards and adversaries. */
  minSize: number;
  maxSize: number;
  maxRewards: number;
  maxAdversaries: number;
}

/** The core's interactive Session: one scenario, one method, its games and units. */
export interface Session extends Handle {
  configure(runSpecJson: string, scenarioJson: string): Reply<null>;
  load(scenarioJson: string): Reply<null>;
  scenarioJson(): Reply<string>;
  newGame(): Reply<null>;
  train(epochs: number): Reply<TrainingSlice>;
  /** -1: the method's move; 0-3: that action. */
  step(action: number): Reply<null>;
  snapshot(): Reply<Snapshot>;
  optimum(): Reply<OptimumSummary>;
  exactStates(): Reply<number>;
  actionValues(): Reply<ActionValues>;
  forecast(steps: number): Reply<Vector<Vector<number>>>;
  plannedPath(): Reply<Vector<PlannedStep>>;
  transitions(): Reply<Vector<TransitionView>>;
  visits(): Reply<Vector<number>>;
  evaluation(): Reply<PolicyEvaluation>;
  replicationSeed(index: number): Reply<string>;
  runUnit(seed: string): Reply<UnitOutcome>;
  unitOptimum(): Reply<number>;
  defaultEpochs(): Reply<number>;
  defaultPhi(): Reply<number>;
  replicateNext(): Reply<UnitOutcome>;
  replicationSummary(): Reply<UnitSummary>;
  networkJson(): Reply<string>;
  loadNetwork(json: string): Reply<null>;
}

export interface SessionClass {
  new (): Session;
  registryJson(): Reply<string>;
  comparisonRows(columnsJson: string): Reply<string>;
  shippedScenarios(): Reply<Vector<string>>;
  inputLimits(): InputLimits;
  validate(scenarioJson: string): Reply<null>;
  compareUnitSeed(runSpecJson: string, index: number): Reply<string>;
  parseShareHash(hash: string): Reply<string>;
  shareHash(sharedRunJson: string): Reply<string>;
  commandLine(runSpecJson: string, scenarioFile: string): Reply<string>;
}

/** The module's classes (web/bindings.cpp's EMSCRIPTEN_BINDINGS). */
export interface CasevacModule {
  Session: SessionClass;
  CellVector: VectorClass<Cell>;
  IntVector: VectorClass<number>;
  DoubleVector: VectorClass<number>;
  DoubleMatrix: VectorClass<Vector<number>>;
  StringVector: VectorClass<string>;
  ActionValuesVector: VectorClass<ActionValuesOfCell>;
  TrainingEpisodeVector: VectorClass<TrainingEpisode>;
  PlannedStepVector: VectorClass<PlannedStep>;
  TransitionViewVector: VectorClass<TransitionView>;
}

/** Emscripten's module options (e.g. wasmBinary, locateFile). */
export interface ModuleOptions {
  wasmBinary?: ArrayBuffer | Uint8Array;
  locateFile?: (path: string, scriptDirectory: string) => string;
  [option: string]: unknown;
}

/** Instantiates the module (in node, reads casevac.wasm beside this file). */
export default function createCasevac(options?: ModuleOptions): Promise<CasevacModule>;
