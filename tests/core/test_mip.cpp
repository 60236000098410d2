// The solver layer: tiny MIPs with known optima, infeasibility, a forced time limit, GLPK fatal
// errors caught as kError (the process, or the WebAssembly module, lives on), the log sink, the
// CPLEX LP writer and, natively, concurrent solves on two threads.
#include <cstdio>
#include <filesystem>

#include "casevac/plan/mip.h"
#include "support.h"

#ifndef __EMSCRIPTEN__
#include <thread>
#endif

using namespace casevac;

namespace {

// max 8a + 11b + 6c + 4d  s.t.  5a + 7b + 4c + 3d <= 14, binary: optimum 21 at (0, 1, 1, 1);
// the LP relaxation is fractional (22), so branch-and-bound has work to do.
MipModel knapsack() {
  MipModel m;
  for (double value : {8.0, 11.0, 6.0, 4.0}) m.add_binary(-value);
  m.add_row(-kInfinity, 14.0, {0, 1, 2, 3}, {5.0, 7.0, 4.0, 3.0});
  return m;
}

// A larger knapsack whose relaxation is fractional: the search cannot end before its first node.
MipModel hard_knapsack() {
  MipModel m;
  std::vector<int> columns;
  std::vector<double> weights;
  for (int j = 0; j < 40; ++j) {
    m.add_binary(-(31.0 + (j * 37) % 23));
    columns.push_back(j);
    weights.push_back(17.0 + (j * 53) % 29);
  }
  m.add_row(-kInfinity, 301.5, columns, weights);
  return m;
}

// 20 items, 3 capacity rows: branch-and-bound finds the optimum (-252) after a few nodes and then
// still has to close the tree.
MipModel multi_knapsack() {
  MipModel m;
  for (int j = 0; j < 20; ++j) m.add_binary(-(20.0 + (j * 37 + 1) % 29));
  for (int r = 0; r < 3; ++r) {
    std::vector<int> columns;
    std::vector<double> weights;
    for (int j = 0; j < 20; ++j) {
      columns.push_back(j);
      weights.push_back(10.0 + (j * (53 + 7 * r) + 11 * r + 1) % 31);
    }
    m.add_row(-kInfinity, 130.0, columns, weights);
  }
  return m;
}

}  // namespace

TEST_CASE("a tiny knapsack MIP has its known optimum, with and without presolve") {
  for (bool presolve : {true, false}) {
    SolveOptions options;
    options.presolve = presolve;
    const SolveResult r = solve_mip(knapsack(), options);
    REQUIRE(r.status == SolveStatus::kOptimal);
    CHECK(r.objective == doctest::Approx(-21.0));
    CHECK(r.values == std::vector<double>{0, 1, 1, 1});
    CHECK(r.seconds >= 0.0);
  }
}

TEST_CASE("an incumbent: checked, taken as GLPK's first, kept on ties, replaced by a better one") {
  // Two items of value 5 fit one at a time: (1, 0) and (0, 1) tie; (0, 0) is worse.
  MipModel tie;
  tie.add_binary(-5.0);
  tie.add_binary(-5.0);
  tie.add_row(-kInfinity, 1.0, {0, 1}, {1.0, 1.0});
  const SolveResult first = solve_mip(tie);
  REQUIRE(first.status == SolveStatus::kOptimal);
  for (const std::vector<double>& start : {std::vector<double>{1, 0}, std::vector<double>{0, 1}}) {
    const SolveResult kept = solve_mip(tie, {}, start);
    REQUIRE(kept.status == SolveStatus::kOptimal);
    CHECK(kept.values == start);  // GLPK replaces it only by a strictly better solution
  }
  const SolveResult better = solve_mip(knapsack(), {}, std::vector<double>{1, 0, 0, 0});
  REQUIRE(better.status == SolveStatus::kOptimal);
  CHECK(better.values == std::vector<double>{0, 1, 1, 1});
  CHECK(violation(knapsack(), std::vector<double>{0, 1, 1, 1}) == 0.0);
  CHECK(violation(knapsack(), std::vector<double>{1, 1, 1, 0}) == doctest::Approx(2.0));  // 16 > 14
  const SolveResult infeasible = solve_mip(knapsack(), {}, std::vector<double>{1, 1, 1, 0});
  CHECK(infeasible.status == SolveStatus::kError);
  CHECK(infeasible.message.find("not a feasible solution") != std::string::npos);
  const SolveResult fractional = solve_mip(knapsack(), {}, std::vector<double>{0.5, 0, 0, 0});
  CHECK(fractional.status == SolveStatus::kError);
  const SolveResult short_one = solve_mip(knapsack(), {}, std::vector<double>{1, 0});
  CHECK(short_one.status == SolveStatus::kError);
  CHECK(short_one.message.find("2 values for 4 columns") != std::string::npos);
  SolveOptions target;  // a target the incumbent meets stops the search at it
  target.objective_target = -8.0;
  const SolveResult stopped = solve_mip(knapsack(), target, std::vector<double>{1, 0, 0, 0});
  CHECK(stopped.status == SolveStatus::kFeasible);
  CHECK(stopped.values == std::vector<double>{1, 0, 0, 0});
}

TEST_CASE("GLPK's cuts and heuristics, one by one, leave the optimum where it is") {
  const double optimum = solve_mip(multi_knapsack()).objective;
  for (int option = 0; option < 7; ++option) {
    SolveOptions o;
    o.cuts = {option == 0, option == 1, option == 2, option == 3};
    o.heuristics = {option == 4, option == 5, option != 6};
    CAPTURE(option);
    const SolveResult r = solve_mip(multi_knapsack(), o);
    CHECK(r.status == SolveStatus::kOptimal);
    CHECK(r.objective == doctest::Approx(optimum));
  }
}

TEST_CASE("an LP, an offset and bounds of every kind") {
  MipModel m;
  const int x = m.add_column(1.0, -kInfinity, kInfinity, false);  // free
  const int y = m.add_column(2.0, 1.0, kInfinity, false);         // lower only
  const int z = m.add_column(-1.0, -kInfinity, 3.0, false);       // upper only
  const int w = m.add_column(5.0, 2.0, 2.0, true);                // fixed
  m.objective_offset = 10.0;
  m.add_row(1.5, kInfinity, {x}, {1.0});
  m.add_row(-kInfinity, 4.0, {y, z}, {1.0, 1.0});
  const SolveResult r = solve_mip(m);
  REQUIRE(r.status == SolveStatus::kOptimal);
  CHECK(r.values[x] == doctest::Approx(1.5));
  CHECK(r.values[y] == doctest::Approx(1.0));
  CHECK(r.values[z] == doctest::Approx(3.0));
  CHECK(r.values[w] == 2.0);
  CHECK(r.objective == doctest::Approx(1.5 + 2.0 - 3.0 + 10.0 + 10.0));
}

TEST_CASE("infeasible models: relaxation infeasible, and integer infeasible only") {
  MipModel relaxation;
  relaxation.add_binary(1.0);
  relaxation.add_binary(1.0);
  relaxation.add_row(3.0, kInfinity, {0, 1}, {1.0, 1.0});
  MipModel integer;  // 2x = 1 has the LP solution x = 1/2 and no integer one
  integer.add_column(1.0, 0.0, 10.0, true);
  integer.add_row(1.0, 1.0, {0}, {2.0});
  for (bool presolve : {true, false}) {
    SolveOptions options;
    options.presolve = presolve;
    for (const MipModel* m : {&relaxation, &integer}) {
      const SolveResult r = solve_mip(*m, options);
      CHECK(r.status == SolveStatus::kInfeasible);
      CHECK_FALSE(r.has_solution());
    }
  }
}

TEST_CASE("the LP relaxation: its optimum, values and row duals; infeasible and fatal cases") {
  // The knapsack's relaxation takes a and b whole and half of c: -22, and a unit more capacity
  // is worth c's ratio, 6/4, so the row's dual is -1.5 (minimising, an upper bound held tight).
  const LpSolution lp = solve_relaxation(knapsack());
  REQUIRE(lp.status == SolveStatus::kOptimal);
  CHECK(lp.objective == doctest::Approx(-22.0));
  REQUIRE(lp.values.size() == 4);
  CHECK(lp.values[0] == doctest::Approx(1.0));
  CHECK(lp.values[1] == doctest::Approx(1.0));
  CHECK(lp.values[2] == doctest::Approx(0.5));
  CHECK(lp.values[3] == doctest::Approx(0.0));
  REQUIRE(lp.row_duals.size() == 1);
  CHECK(lp.row_duals[0] == doctest::Approx(-1.5));
  CHECK(solve_mip(knapsack()).objective > lp.objective);  // a lower bound: -21 > -22
  MipModel infeasible;
  infeasible.add_binary(1.0);
  infeasible.add_row(2.0, kInfinity, {0}, {1.0});
  const LpSolution none = solve_relaxation(infeasible);
  CHECK(none.status == SolveStatus::kInfeasible);
  CHECK(none.row_duals.empty());
  MipModel duplicate = knapsack();  // a row naming one column twice: a GLPK fatal error
  duplicate.add_row(-kInfinity, 1.0, {0, 0}, {1.0, 1.0});
  const LpSolution failed = solve_relaxation(duplicate);
  CHECK(failed.status == SolveStatus::kError);
  CHECK(failed.message.find("GLPK fatal error") == 0);
}

TEST_CASE("a time limit of one millisecond stops the search at its first check") {
  // GLPK tests (limit - 1 ms) <= elapsed before each node: with 1 ms that holds at once.
  SolveOptions options;
  options.time_limit_seconds = 0.001;
  const SolveResult r = solve_mip(hard_knapsack(), options);
  CHECK(r.status == SolveStatus::kTimeLimit);
  const SolveResult full = solve_mip(hard_knapsack());
  CHECK(full.status == SolveStatus::kOptimal);
  CHECK(full.nodes >= 1);
}

TEST_CASE("a node limit stops branch-and-bound at the same node every time, with its incumbent") {
  const SolveResult full = solve_mip(multi_knapsack());
  REQUIRE(full.status == SolveStatus::kOptimal);
  REQUIRE(full.nodes > 3);
  SolveOptions options;
  options.node_limit = 3;
  const SolveResult capped = solve_mip(multi_knapsack(), options);
  CHECK(capped.status == SolveStatus::kNodeLimit);
  CHECK(capped.nodes > 3);  // stopped at the first check past the limit (a branching adds two)
  CHECK(capped.nodes <= 5);
  CHECK(solve_status_name(capped.status) == "node_limit");
  if (capped.has_solution()) {
    CHECK(violation(multi_knapsack(), capped.values) == 0.0);
    CHECK(capped.objective >= full.objective - 1e-9);
  }
  const SolveResult again = solve_mip(multi_knapsack(), options);
  CHECK(again.nodes == capped.nodes);
  CHECK(again.values == capped.values);
  options.node_limit = full.nodes;  // never passed: the search ends as without a limit
  const SolveResult roomy = solve_mip(multi_knapsack(), options);
  CHECK(roomy.status == SolveStatus::kOptimal);
  CHECK(roomy.nodes == full.nodes);
  CHECK(roomy.values == full.values);
}

TEST_CASE("an objective target stops the search at a good enough plan; branching rules agree") {
  const SolveResult optimum = solve_mip(multi_knapsack());
  REQUIRE(optimum.status == SolveStatus::kOptimal);
  CHECK(optimum.objective == doctest::Approx(-252.0));
  SolveOptions options;
  options.objective_target = optimum.objective;  // reached only by an optimal solution
  const SolveResult reached = solve_mip(multi_knapsack(), options);
  CHECK(reached.status == SolveStatus::kFeasible);
  CHECK(reached.objective == doctest::Approx(optimum.objective));
  CHECK(reached.nodes < optimum.nodes);
  options.objective_target = optimum.objective - 1.0;  // never reached: searched to the end
  CHECK(solve_mip(multi_knapsack(), options).status == SolveStatus::kOptimal);
  for (Branching b : {Branching::kMostFractional, Branching::kFirstFractional}) {
    SolveOptions branching;
    branching.branching = b;
    const SolveResult r = solve_mip(multi_knapsack(), branching);
    CHECK(r.status == SolveStatus::kOptimal);
    CHECK(r.objective == doctest::Approx(optimum.objective));
  }
}

TEST_CASE("GLPK fatal errors come back as kError and the next solve works") {
  MipModel duplicate = knapsack();
  duplicate.add_row(-kInfinity, 1.0, {0, 0}, {1.0, 1.0});  // glp_set_mat_row rejects this
  const SolveResult r = solve_mip(duplicate);
  CHECK(r.status == SolveStatus::kError);
  CHECK(r.message.find("duplicate column indices") != std::string::npos);
  CHECK_FALSE(r.has_solution());

  MipModel out_of_range = knapsack();
  out_of_range.add_row(-kInfinity, 1.0, {7}, {1.0});
  const SolveResult range = solve_mip(out_of_range);
  CHECK(range.status == SolveStatus::kError);
  CHECK(range.message.find("out of range") != std::string::npos);

  const SolveResult after = solve_mip(knapsack());
  CHECK(after.status == SolveStatus::kOptimal);
  CHECK(after.objective == doctest::Approx(-21.0));
}

TEST_CASE("bounds GLPK refuses are reported with its message") {
  MipModel m;
  m.add_column(1.0, 0.5, 3.0, true);  // an integer column with a fractional bound
  const SolveResult r = solve_mip(m);
  CHECK(r.status == SolveStatus::kError);
  CHECK(r.message.find("incorrect bounds") != std::string::npos);
  CHECK(r.message.find("column 1") != std::string::npos);
}

TEST_CASE("GLPK is silent unless verbose, and then writes to the log sink") {
  std::string log;
  SolveOptions options;
  options.log = [&log](std::string_view text) { log.append(text); };
  CHECK(solve_mip(hard_knapsack(), options).status == SolveStatus::kOptimal);
  CHECK(log.empty());
  options.verbose = true;
  CHECK(solve_mip(hard_knapsack(), options).status == SolveStatus::kOptimal);
  CHECK(log.find("mip =") != std::string::npos);  // the branch-and-bound progress lines
}

TEST_CASE("a model written as CPLEX LP names its columns and rows") {
  MipModel m = knapsack();
  m.column_names = {"a", "b", "c", "d"};
  m.row_names = {"capacity"};
  const std::string path =
      (std::filesystem::temp_directory_path() / "casevac_test_knapsack.lp").string();
  REQUIRE(write_cplex_lp(m, path).ok());
  const std::string lp = casevac::testing::read_text(path);
  std::remove(path.c_str());
  CHECK(lp.find("Minimize") != std::string::npos);
  CHECK(lp.find("capacity:") != std::string::npos);
  CHECK(lp.find("+ 7 b") != std::string::npos);
  CHECK(lp.find("Generals") != std::string::npos);
  const auto bad = write_cplex_lp(m, "/nonexistent-directory/model.lp");
  CHECK_FALSE(bad.ok());
}

#ifndef __EMSCRIPTEN__
TEST_CASE("solves on two threads at once give the same answers (GLPK built reentrant)") {
  REQUIRE(solver_is_thread_safe());
  const SolveResult expected = solve_mip(knapsack());  // the last model each thread solves
  MipModel duplicate = knapsack();
  duplicate.add_row(-kInfinity, 1.0, {0, 0}, {1.0, 1.0});
  std::vector<SolveResult> results(2);
  std::vector<int> errors(2, 0);
  auto work = [&](int slot) {  // thread 1 also runs into GLPK's fatal error path now and then
    for (int k = 0; k < 20; ++k) {
      if (slot == 1 && k % 5 == 0)
        errors[slot] += solve_mip(duplicate).status == SolveStatus::kError;
      results[slot] = solve_mip(k % 2 ? knapsack() : hard_knapsack());
    }
  };
  std::thread first(work, 0);
  std::thread second(work, 1);
  first.join();
  second.join();
  CHECK(errors[1] == 4);
  for (const SolveResult& r : results) {
    CHECK(r.status == SolveStatus::kOptimal);
    CHECK(r.values == expected.values);
    CHECK(r.nodes == expected.nodes);
  }
}
#endif
