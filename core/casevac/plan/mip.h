// Mixed-integer programs and the solver behind them (GLPK).
//
// A `MipModel` is a plain value: columns with bounds, objective coefficients and integrality, and
// sparse rows (compressed by row) with bounds; the sense is always minimise. `solve_mip` loads it
// into GLPK, runs the MIP presolver and branch-and-bound (glp_intopt) and maps every GLPK outcome
// to a `SolveStatus`; GLPK's terminal output is silenced unless `SolveOptions::verbose` routes it
// to the caller's log sink, and a GLPK fatal error (a failed GLPK check, e.g. duplicate column
// indices in a row) comes back as kError with GLPK's message instead of aborting the process or
// the WebAssembly module. Only glpk_solver.cpp includes <glpk.h>.
//
// Threads: each solve creates and frees its own GLPK problem and environment. That is safe on
// several threads at once only when GLPK keeps its environment in thread-local storage
// (`solver_is_thread_safe()`: true for Debian's libglpk, built reentrant; false for our
// WebAssembly build, which is single-threaded).
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "casevac/game/result.h"

namespace casevac {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

struct MipModel {
  // Columns (variables).
  std::vector<double> objective;     ///< cost of each column
  std::vector<double> column_lower;  ///< -kInfinity for none
  std::vector<double> column_upper;  ///< kInfinity for none
  std::vector<uint8_t> integer;      ///< 1 when the column is integer
  double objective_offset = 0;       ///< constant added to the objective
  // Rows (constraints) lower <= sum(value * column) <= upper, compressed by row: row r holds
  // entries row_start[r] .. row_start[r + 1] - 1 of row_column / row_value.
  std::vector<double> row_lower;
  std::vector<double> row_upper;
  std::vector<int> row_start{0};
  std::vector<int> row_column;
  std::vector<double> row_value;
  // Optional names (empty, or one per column / row), used only by write_cplex_lp.
  std::vector<std::string> column_names;
  std::vector<std::string> row_names;

  int column_count() const { return static_cast<int>(objective.size()); }
  int row_count() const { return static_cast<int>(row_lower.size()); }
  int64_t nonzero_count() const { return static_cast<int64_t>(row_value.size()); }

  /// Appends a column and returns its index.
  int add_column(double cost, double lower, double upper, bool is_integer);
  /// Appends a binary column (bounds 0..1, integer) and returns its index.
  int add_binary(double cost) { return add_column(cost, 0.0, 1.0, true); }
  /// Appends the row lower <= sum(values[k] * columns[k]) <= upper and returns its index.
  int add_row(double lower, double upper, const std::vector<int>& columns,
              const std::vector<double>& values);
  /// Adds an entry to the row being assembled (the one close_row will append).
  void add_entry(int column, double value) {
    row_column.push_back(column);
    row_value.push_back(value);
  }
  /// Number of entries added since the last row was appended.
  int open_entries() const { return static_cast<int>(row_column.size()) - row_start.back(); }
  /// Appends the row of the entries added since the last one, with these bounds.
  int close_row(double lower, double upper);
};

enum class SolveStatus : uint8_t {
  kOptimal,     ///< proven optimal (within the gap when one was set: see kFeasible)
  kFeasible,    ///< a feasible solution; the search stopped at the gap tolerance or the target
  kInfeasible,  ///< no integer feasible solution exists
  kTimeLimit,   ///< the time limit stopped the search; values hold the incumbent, if any
  kNodeLimit,   ///< the node limit stopped the search; values hold the incumbent, if any
  kError,       ///< GLPK failed (numerical trouble, unbounded relaxation, a fatal error...)
};

/// "optimal", "feasible", "infeasible", "time_limit", "node_limit" or "error".
std::string_view solve_status_name(SolveStatus status);

/// Which fractional variable branch-and-bound branches on.
enum class Branching : uint8_t {
  kDriebeckTomlin,   ///< GLPK's default heuristic (GLP_BR_DTH)
  kMostFractional,   ///< the variable closest to 1/2 (GLP_BR_MFV)
  kFirstFractional,  ///< the lowest-numbered fractional variable (GLP_BR_FFV)
};

/// Receives GLPK's terminal output, one chunk at a time, when SolveOptions::verbose is set.
using LogSink = std::function<void(std::string_view text)>;

/// GLPK's cutting planes (glp_iocp's *_cuts), all off by default as in GLPK.
struct Cuts {
  bool gomory = false;  ///< Gomory's mixed integer cuts
  bool mir = false;     ///< mixed integer rounding cuts
  bool cover = false;   ///< mixed cover cuts
  bool clique = false;  ///< clique cuts
};

/// GLPK's primal heuristics (glp_iocp's *_heur), GLPK's defaults.
struct Heuristics {
  bool feasibility_pump = false;
  bool proximity_search = false;
  bool simple_rounding = true;
};

struct SolveOptions {
  double time_limit_seconds = kInfinity;  ///< per solve; GLPK counts milliseconds
  /// Stop branch-and-bound once it has created more nodes than this: unlike the time limit, the
  /// same model stops at the same node on every machine (same seed, same result).
  std::optional<int64_t> node_limit;
  double relative_gap = 0.0;  ///< stop once (incumbent - bound) / |incumbent| <= gap
  /// Stop at the first solution whose objective is at most this (e.g. a known lower bound).
  std::optional<double> objective_target;
  bool presolve = true;  ///< GLPK's MIP presolver (else: simplex, then B&B); off with an incumbent
  Branching branching = Branching::kDriebeckTomlin;
  Cuts cuts;
  Heuristics heuristics;
  bool verbose = false;  ///< route GLPK's output to `log` (else silent)
  LogSink log;
};

struct SolveResult {
  SolveStatus status = SolveStatus::kError;
  double objective = 0;        ///< of the solution in `values` (offset included)
  std::vector<double> values;  ///< one per column (integer columns rounded); empty if none found
  int64_t nodes = 0;           ///< branch-and-bound nodes created (0 when presolve decided)
  double seconds = 0;          ///< wall time of the solve, measured with GLPK's clock
  std::string message;         ///< why, for kError (GLPK's own message when it had one)

  bool has_solution() const { return !values.empty(); }
};

/// Solves `model` (minimise) with GLPK. Never aborts: GLPK fatal errors come back as kError.
/// `incumbent`, when given (one value per column), is checked to be a feasible solution (kError
/// if not) and becomes GLPK's first incumbent, installed before the root's LP; the MIP presolver
/// is then off, since GLPK's callbacks see its transformed columns. Ties go to the incumbent:
/// GLPK replaces it only by a strictly better solution.
SolveResult solve_mip(const MipModel& model, const SolveOptions& options = {},
                      std::span<const double> incumbent = {});

/// The LP relaxation of a model (integrality dropped), as GLPK's primal simplex solves it.
struct LpSolution {
  SolveStatus status = SolveStatus::kError;  ///< kOptimal, kInfeasible, kTimeLimit or kError
  double objective = 0;           ///< offset included; a lower bound on the model's optimum
  std::vector<double> values;     ///< one per column when optimal
  std::vector<double> row_duals;  ///< one per row when optimal (for minimising: <= 0 on an upper
                                  ///< bound that holds tight)
  double seconds = 0;
  std::string message;  ///< why, for kError
};

/// Solves the LP relaxation of `model` (its rows and columns as given: no presolver). Never
/// aborts. Uses `options`' time limit and log only.
LpSolution solve_relaxation(const MipModel& model, const SolveOptions& options = {});

/// The largest amount by which `values` (one per column) violate the model's column bounds, rows
/// or integrality; 0 for a feasible solution.
double violation(const MipModel& model, std::span<const double> values);

/// Writes `model` in CPLEX LP format to the file `path` (GLPK's glp_write_lp, which can only
/// write to a path; this is the one core function that takes a file path, for cross-checking
/// models with other solvers, e.g. `casevac run --dump-lp DIR`).
Result<Ok> write_cplex_lp(const MipModel& model, const std::string& path);

/// True when solve_mip may run on several threads at once (GLPK built with thread-local storage).
bool solver_is_thread_safe();

/// "GLPK 5.0" (the linked library's version).
std::string solver_version();

}  // namespace casevac
