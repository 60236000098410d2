// The GLPK side of mip.h: the only file that includes <glpk.h>.
//
// Every GLPK call runs inside `run_guarded`, which arms setjmp and installs two hooks in GLPK's
// environment: the terminal hook captures everything GLPK prints (forwarded to the log sink when
// verbose, swallowed otherwise) and the error hook longjmps back out of a GLPK fatal error. As the
// GLPK manual requires, the environment is then freed with glp_free_env (which also frees the
// problem object). The environment is freed after every call in any case, so each solve starts
// from a clean one and a thread leaves nothing behind. Frames between setjmp and longjmp hold no
// C++ object with a destructor: everything that allocates is prepared before `run_guarded`.
#include <glpk.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <csetjmp>

#include "casevac/plan/mip.h"

namespace casevac {
namespace {

constexpr std::size_t kKeptOutput = 4096;  // the tail of GLPK's output kept for error messages

struct Guard {
  std::jmp_buf jump;
  const SolveOptions* options = nullptr;
  std::string output;
};

int on_terminal(void* info, const char* text) {
  Guard& guard = *static_cast<Guard*>(info);
  guard.output += text;
  if (guard.output.size() > 2 * kKeptOutput)
    guard.output.erase(0, guard.output.size() - kKeptOutput);
  if (guard.options->verbose && guard.options->log) guard.options->log(text);
  return 1;  // nonzero: GLPK prints nothing itself
}

[[noreturn]] void on_fatal_error(void* info) {
  std::longjmp(static_cast<Guard*>(info)->jump, 1);
}

// What the branch-and-bound callback reads and writes.
struct Search {
  int64_t nodes = 0;
  const std::optional<double>* target = nullptr;
  bool reached_target = false;
  std::optional<int64_t> node_limit;
  bool reached_node_limit = false;
  const double* incumbent = nullptr;  // x[1..n], GLPK's first incumbent; nullptr: none
  bool incumbent_given = false;
};

void on_search_event(glp_tree* tree, void* info) {
  Search& search = *static_cast<Search*>(info);
  // The incumbent goes in at the first callback that may take one: the root's preprocessing,
  // before its LP (GLPK does not check feasibility; solve_mip has).
  const int reason = glp_ios_reason(tree);
  if (search.incumbent != nullptr && !search.incumbent_given &&
      (reason == GLP_IPREPRO || reason == GLP_IHEUR)) {
    search.incumbent_given = true;
    glp_ios_heur_sol(tree, search.incumbent);
  }
  int total = 0;
  glp_ios_tree_size(tree, nullptr, nullptr, &total);
  search.nodes = total;
  // Incumbents come from integral subproblems and from heuristics (the latter raise no
  // GLP_IBINGO), so the incumbent is checked at every call, before the node limit: a plan that
  // meets the target is reported as such even at the node that passes the limit.
  glp_prob* incumbent = glp_ios_get_prob(tree);
  if (search.target->has_value() && glp_mip_status(incumbent) == GLP_FEAS &&
      glp_mip_obj_val(incumbent) <= **search.target) {
    search.reached_target = true;
    glp_ios_terminate(tree);
  } else if (search.node_limit && total > *search.node_limit) {
    search.reached_node_limit = true;
    glp_ios_terminate(tree);
  }
}

int bound_type(double lower, double upper) {
  const bool has_lower = lower > -kInfinity;
  const bool has_upper = upper < kInfinity;
  if (has_lower && has_upper) return lower == upper ? GLP_FX : GLP_DB;
  if (has_lower) return GLP_LO;
  if (has_upper) return GLP_UP;
  return GLP_FR;
}

int branching_technique(Branching branching) {
  switch (branching) {
    case Branching::kMostFractional:
      return GLP_BR_MFV;
    case Branching::kFirstFractional:
      return GLP_BR_FFV;
    default:
      return GLP_BR_DTH;
  }
}

int milliseconds(double seconds) {
  if (!(seconds < kInfinity)) return INT_MAX;
  return static_cast<int>(std::clamp(std::round(seconds * 1000.0), 0.0, double{INT_MAX - 1}));
}

// What one guarded run does; filled in by the caller before the run, results written back.
struct Work {
  const MipModel* model = nullptr;
  const SolveOptions* options = nullptr;
  const int* row_columns = nullptr;    // per row: one unused entry, then 1-based column numbers
  const double* row_values = nullptr;  // per row: one unused entry, then the coefficients
  const char* lp_path = nullptr;       // write the model there instead of solving it
  bool relaxation_only = false;        // solve the LP relaxation only
  // Results.
  int simplex_code = 0;
  int lp_status = 0;
  int intopt_code = 0;
  int mip_status = 0;
  int write_code = 0;
  double objective = 0;
  double* values = nullptr;     // column_count entries, written when a solution exists
  double* row_duals = nullptr;  // row_count entries, written by a relaxation_only solve
  Search search;
  double milliseconds = 0;
};

void load(glp_prob* problem, const Work& work) {
  const MipModel& m = *work.model;
  glp_set_obj_dir(problem, GLP_MIN);
  glp_set_obj_coef(problem, 0, m.objective_offset);
  if (m.column_count() > 0) glp_add_cols(problem, m.column_count());
  for (int j = 0; j < m.column_count(); ++j) {
    glp_set_col_bnds(problem, j + 1, bound_type(m.column_lower[j], m.column_upper[j]),
                     m.column_lower[j], m.column_upper[j]);
    glp_set_obj_coef(problem, j + 1, m.objective[j]);
    if (m.integer[j]) glp_set_col_kind(problem, j + 1, GLP_IV);
    if (!m.column_names.empty()) glp_set_col_name(problem, j + 1, m.column_names[j].c_str());
  }
  if (m.row_count() > 0) glp_add_rows(problem, m.row_count());
  for (int i = 0; i < m.row_count(); ++i) {
    glp_set_row_bnds(problem, i + 1, bound_type(m.row_lower[i], m.row_upper[i]), m.row_lower[i],
                     m.row_upper[i]);
    const int first = m.row_start[i] + i;  // the row's unused leading entry
    glp_set_mat_row(problem, i + 1, m.row_start[i + 1] - m.row_start[i], work.row_columns + first,
                    work.row_values + first);
    if (!m.row_names.empty()) glp_set_row_name(problem, i + 1, m.row_names[i].c_str());
  }
}

int on_off(bool on) {
  return on ? GLP_ON : GLP_OFF;
}

void solve_lp(glp_prob* problem, Work& work, bool presolve) {
  const SolveOptions& options = *work.options;
  glp_smcp simplex;
  glp_init_smcp(&simplex);
  simplex.msg_lev = options.verbose ? GLP_MSG_ON : GLP_MSG_ERR;
  simplex.presolve = on_off(presolve);  // the LP presolver keeps the columns
  simplex.tm_lim = milliseconds(options.time_limit_seconds);
  work.simplex_code = glp_simplex(problem, &simplex);
  work.lp_status = glp_get_status(problem);
  if (!work.relaxation_only || work.simplex_code != 0 || work.lp_status != GLP_OPT) return;
  work.objective = glp_get_obj_val(problem);
  for (int i = 0; i < work.model->row_count(); ++i) {
    work.row_duals[i] = glp_get_row_dual(problem, i + 1);
  }
  for (int j = 0; j < work.model->column_count(); ++j) {
    work.values[j] = glp_get_col_prim(problem, j + 1);
  }
}

void solve(glp_prob* problem, Work& work) {
  const SolveOptions& options = *work.options;
  const int message_level = options.verbose ? GLP_MSG_ON : GLP_MSG_ERR;
  const bool presolve = options.presolve && work.search.incumbent == nullptr;
  if (!presolve) {  // glp_intopt then needs an optimal basis of the relaxation
    solve_lp(problem, work, options.presolve);
    if (work.simplex_code != 0 || work.lp_status != GLP_OPT) return;
  }
  glp_iocp parameters;
  glp_init_iocp(&parameters);
  parameters.msg_lev = message_level;
  parameters.presolve = on_off(presolve);
  parameters.tm_lim = milliseconds(options.time_limit_seconds);
  parameters.mip_gap = options.relative_gap;
  parameters.br_tech = branching_technique(options.branching);
  parameters.gmi_cuts = on_off(options.cuts.gomory);
  parameters.mir_cuts = on_off(options.cuts.mir);
  parameters.cov_cuts = on_off(options.cuts.cover);
  parameters.clq_cuts = on_off(options.cuts.clique);
  parameters.fp_heur = on_off(options.heuristics.feasibility_pump);
  parameters.ps_heur = on_off(options.heuristics.proximity_search);
  parameters.sr_heur = on_off(options.heuristics.simple_rounding);
  parameters.cb_func = on_search_event;
  work.search.target = &options.objective_target;
  work.search.node_limit = options.node_limit;
  parameters.cb_info = &work.search;
  work.intopt_code = glp_intopt(problem, &parameters);
  work.mip_status = glp_mip_status(problem);
  if (work.mip_status != GLP_OPT && work.mip_status != GLP_FEAS) return;
  work.objective = glp_mip_obj_val(problem);
  for (int j = 0; j < work.model->column_count(); ++j) {
    const double value = glp_mip_col_val(problem, j + 1);
    work.values[j] = work.model->integer[j] ? std::round(value) : value;
  }
}

// Runs `work` on a fresh GLPK problem; false when a GLPK fatal error jumped out. Nothing in this
// frame needs a destructor, and `work` lives in the caller's frame, so its fields survive.
bool run_guarded(Work& work, Guard& guard) {
  if (setjmp(guard.jump) != 0) return false;
  glp_term_hook(on_terminal, &guard);
  glp_error_hook(on_fatal_error, &guard);
  const double start = glp_time();
  glp_prob* problem = glp_create_prob();
  load(problem, work);
  if (work.lp_path != nullptr) {
    work.write_code = glp_write_lp(problem, nullptr, work.lp_path);
  } else if (work.relaxation_only) {
    solve_lp(problem, work, false);
  } else {
    solve(problem, work);
  }
  glp_delete_prob(problem);
  work.milliseconds = glp_time() - start;
  return true;
}

struct GlpkRun {
  bool completed = false;  ///< false: a GLPK fatal error jumped out
  std::string output;      ///< the tail of what GLPK printed
};

// Runs `work` and frees GLPK's environment.
GlpkRun run(Work& work, const SolveOptions& options) {
  const MipModel& m = *work.model;
  CASEVAC_ASSERT(
      m.column_lower.size() == m.objective.size() && m.column_upper.size() == m.objective.size() &&
      m.integer.size() == m.objective.size() && m.row_upper.size() == m.row_lower.size() &&
      m.row_start.size() == m.row_lower.size() + 1 && m.row_column.size() == m.row_value.size() &&
      static_cast<std::size_t>(m.row_start.back()) == m.row_column.size());
  // GLPK reads entries 1..len of a row's arrays: each row gets one unused leading entry, and
  // column numbers are 1-based.
  std::vector<int> columns;
  std::vector<double> values;
  columns.reserve(m.row_column.size() + m.row_lower.size());
  values.reserve(columns.capacity());
  for (int i = 0; i < m.row_count(); ++i) {
    columns.push_back(0);
    values.push_back(0.0);
    for (int k = m.row_start[i]; k < m.row_start[i + 1]; ++k) {
      columns.push_back(m.row_column[k] + 1);
      values.push_back(m.row_value[k]);
    }
  }
  work.row_columns = columns.data();
  work.row_values = values.data();
  Guard guard;
  guard.options = &options;
  GlpkRun outcome;
  outcome.completed = run_guarded(work, guard);
  glp_free_env();
  outcome.output = std::move(guard.output);
  while (!outcome.output.empty() && outcome.output.back() == '\n') outcome.output.pop_back();
  return outcome;
}

// The last `lines` lines GLPK printed, joined with "; " after ": " (empty when it printed nothing).
std::string glpk_said(const std::string& output, int lines = 1) {
  if (output.empty()) return "";
  std::size_t begin = output.size();
  for (int k = 0; k < lines && begin != std::string::npos && begin > 0; ++k) {
    begin = output.rfind('\n', begin - 1);
  }
  std::string text = begin == std::string::npos ? output : output.substr(begin + 1);
  for (std::size_t at = text.find('\n'); at != std::string::npos; at = text.find('\n', at))
    text.replace(at, 1, "; ");
  return ": " + text;
}

SolveStatus intopt_status(const Work& work, std::string& message) {
  switch (work.intopt_code) {
    case 0:
      if (work.mip_status == GLP_OPT) return SolveStatus::kOptimal;
      if (work.mip_status == GLP_NOFEAS) return SolveStatus::kInfeasible;
      message = "glp_intopt ended without a solution status";
      return SolveStatus::kError;
    case GLP_ENOPFS:
      return SolveStatus::kInfeasible;
    case GLP_EMIPGAP:
      return SolveStatus::kFeasible;
    case GLP_ESTOP:
      if (work.search.reached_target) return SolveStatus::kFeasible;
      if (work.search.reached_node_limit) return SolveStatus::kNodeLimit;
      message = "the search was stopped";
      return SolveStatus::kError;
    case GLP_ETMLIM:
      return SolveStatus::kTimeLimit;
    case GLP_ENODFS:
      message = "the LP relaxation is unbounded";
      return SolveStatus::kError;
    case GLP_EBOUND:
      message = "incorrect bounds";
      return SolveStatus::kError;
    case GLP_EFAIL:
      message = "GLPK could not solve an LP relaxation";
      return SolveStatus::kError;
    default:
      message = "glp_intopt failed (code " + std::to_string(work.intopt_code) + ")";
      return SolveStatus::kError;
  }
}

SolveStatus simplex_status(const Work& work, std::string& message) {
  // With the LP presolver, an infeasible or unbounded relaxation comes back as a return code.
  if ((work.simplex_code == 0 && work.lp_status == GLP_NOFEAS) || work.simplex_code == GLP_ENOPFS)
    return SolveStatus::kInfeasible;
  if (work.simplex_code == GLP_ETMLIM) return SolveStatus::kTimeLimit;
  message = work.lp_status == GLP_UNBND || work.simplex_code == GLP_ENODFS
                ? "the LP relaxation is unbounded"
                : "glp_simplex failed (code " + std::to_string(work.simplex_code) + ")";
  return SolveStatus::kError;
}

}  // namespace

SolveResult solve_mip(const MipModel& model, const SolveOptions& options,
                      std::span<const double> incumbent) {
  SolveResult result;
  std::vector<double> values(model.column_count());
  Work work;
  work.model = &model;
  work.options = &options;
  work.values = values.data();
  std::vector<double> first;  // the incumbent as GLPK reads it: x[1..n]
  if (!incumbent.empty()) {
    if (static_cast<int>(incumbent.size()) != model.column_count()) {
      result.message = "the incumbent has " + std::to_string(incumbent.size()) + " values for " +
                       std::to_string(model.column_count()) + " columns";
      return result;
    }
    if (const double by = violation(model, incumbent); by > 1e-9) {
      result.message =
          "the incumbent is not a feasible solution (violation " + std::to_string(by) + ")";
      return result;
    }
    first.assign(1, 0.0);
    first.insert(first.end(), incumbent.begin(), incumbent.end());
    work.search.incumbent = first.data();
  }
  const GlpkRun outcome = run(work, options);
  if (!outcome.completed) {
    result.message = "GLPK fatal error" + glpk_said(outcome.output, 2);
    return result;
  }
  result.nodes = work.search.nodes;
  result.seconds = work.milliseconds / 1000.0;
  const bool relaxation_solved = (options.presolve && incumbent.empty()) ||
                                 (work.simplex_code == 0 && work.lp_status == GLP_OPT);
  result.status = relaxation_solved ? intopt_status(work, result.message)
                                    : simplex_status(work, result.message);
  if (result.status == SolveStatus::kError) result.message += glpk_said(outcome.output);
  if (relaxation_solved && (work.mip_status == GLP_OPT || work.mip_status == GLP_FEAS)) {
    result.objective = work.objective;
    result.values = std::move(values);
  }
  return result;
}

LpSolution solve_relaxation(const MipModel& model, const SolveOptions& options) {
  LpSolution result;
  std::vector<double> duals(model.row_count());
  std::vector<double> values(model.column_count());
  Work work;
  work.model = &model;
  work.options = &options;
  work.relaxation_only = true;
  work.row_duals = duals.data();
  work.values = values.data();
  const GlpkRun outcome = run(work, options);
  if (!outcome.completed) {
    result.message = "GLPK fatal error" + glpk_said(outcome.output, 2);
    return result;
  }
  result.seconds = work.milliseconds / 1000.0;
  if (work.simplex_code == 0 && work.lp_status == GLP_OPT) {
    result.status = SolveStatus::kOptimal;
    result.objective = work.objective;
    result.row_duals = std::move(duals);
    result.values = std::move(values);
    return result;
  }
  result.status = simplex_status(work, result.message);
  if (result.status == SolveStatus::kError) result.message += glpk_said(outcome.output);
  return result;
}

Result<Ok> write_cplex_lp(const MipModel& model, const std::string& path) {
  Work work;
  work.model = &model;
  work.lp_path = path.c_str();
  const SolveOptions options;
  const GlpkRun outcome = run(work, options);
  if (!outcome.completed)
    return Error{ErrorCode::kInternal, "GLPK fatal error" + glpk_said(outcome.output, 2)};
  if (work.write_code != 0)
    return invalid_input("cannot write " + path + glpk_said(outcome.output));
  return Ok{};
}

bool solver_is_thread_safe() {
  return glp_config("TLS") != nullptr;
}

std::string solver_version() {
  return std::string("GLPK ") + glp_version();
}

}  // namespace casevac
