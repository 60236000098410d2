// The method registry: the one place that names every method and its profiles, says which
// parameters each reads and which extras it offers, explains it, and builds it. `casevac run`,
// `casevac replicate`, the web page and the tests all construct methods here, so no front end
// names a concrete method type (OpenSpiel's registry, as one table).
//
// Adding a method: write its adaptor, a MethodAdaptor in session/<name>_method.cpp with a
// factory, and add its entry to the table in registry.cpp. Adding a profile to a method: add the
// name to `Profile` (game/profile.h) once, give the method's config function its case, and list
// it in the method's entry. No front end changes: their flags, menus and checks come from here.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "casevac/game/profile.h"
#include "casevac/methods/method_adaptor.h"

namespace casevac {

/// The most methods the registry holds (the table's and those tests register).
inline constexpr std::size_t kMaxMethods = 32;

/// The largest --epochs and --observations (k) a method accepts.
inline constexpr int kMaxEpochs = 10'000'000;
inline constexpr int kMaxObservations = 1'000'000;

/// A parameter a method may read (MethodParams' fields; `casevac run --<name>`).
enum class Param : uint8_t {
  kEpochs = 1,
  kObservations = 2,
  kPhi = 4,
  kEstimateSeed = 8,
  kAllEpochs = 16,
};

/// An extra a method's units offer (UnitHooks; `casevac run --<name>`).
enum class Hook : uint8_t {
  kTrace = 1,
  kSaveModel = 2,
  kDumpLp = 4,
};

/// How a parameter's value is written: a count (decimal digits), a number (decimal, finite),
/// a seed (decimal digits, 0 .. 2^64-1) or a switch (given or not).
enum class ParamKind : uint8_t { kCount, kNumber, kSeed, kSwitch };

/// A parameter of the methods: one row of the table from which `casevac run`'s flags, the page's
/// fields, the share link's fields and both command lines are generated. Reading a value checks
/// its spelling; its range is checked once, by check_params, when the run is prepared.
struct ParamSpec {
  Param param;
  std::string_view name;      ///< `casevac run --<name>`, and the run request's field
  std::string_view link_key;  ///< the share link's field ("k" for observations)
  std::string_view label;     ///< the page's field
  std::string_view help;
  ParamKind kind;
  double min = 0;  ///< counts and numbers: the smallest value check_params accepts
  double max = 0;  ///< counts: the largest
  /// Sets the parameter in `params` from `text` as written (a switch: "true" or "false"); an
  /// error says what the spelling must be.
  Result<Ok> (*read)(std::string_view text, MethodParams& params);
  /// The parameter's value in `params` as text, nullopt when unset (the profile's own value).
  std::optional<std::string> (*write)(const MethodParams& params);
};

/// Every parameter, in the order front ends show them.
std::span<const ParamSpec> param_table();
const ParamSpec& param_spec(Param param);
/// The row named `name` (the flag without "--"), if any.
const ParamSpec* find_param(std::string_view name);

/// An extra a method's units offer on the command line: `casevac run --<name> PATH`.
struct HookSpec {
  Hook hook;
  std::string_view name;
  std::string_view help;
};
std::span<const HookSpec> hook_table();
const HookSpec& hook_spec(Hook hook);

/// A profile as front ends present it: its name, a caption for menus and one sentence.
struct ProfileSpec {
  Profile profile;
  std::string_view caption;  ///< "improved (as built today)"
  std::string_view help;
};
/// Every profile, in menu order.
std::span<const ProfileSpec> profile_table();
const ProfileSpec& profile_spec(Profile profile);

/// A learner's training epochs of a unit under `profile` on `scenario` when none are given.
using DefaultEpochs = int (*)(Profile profile, const Scenario& scenario);

/// A planner's risk weight phi under `profile` on `scenario` when none is given.
using DefaultPhi = double (*)(Profile profile, const Scenario& scenario);

/// A profile's own paragraph about a method: what that profile of it does.
struct ProfileHelp {
  Profile profile;
  std::string_view text;
};

struct MethodEntry {
  std::string_view name;              ///< as `casevac run --method` takes it
  std::string_view label;             ///< for menus
  std::string_view help;              ///< one paragraph: what the method does and what a unit is
  std::span<const Profile> profiles;  ///< empty: the method has no profiles
  uint8_t params = 0;                 ///< Param bits it reads
  uint8_t hooks = 0;                  ///< Hook bits its units offer
  bool learns = false;                ///< has a training phase (epochs)
  bool has_cli = true;                ///< `casevac run --method NAME` plays it
  MethodFactory create = nullptr;
  DefaultEpochs default_epochs = nullptr;  ///< learners only
  DefaultPhi default_phi = nullptr;        ///< methods that read phi only
  /// For the page: a paragraph per profile (the selected one's is shown first), and `guide`, how
  /// to use the method there.
  std::span<const ProfileHelp> profile_help;
  std::string_view guide;
  bool is_default = false;  ///< the method a new Session shows
  /// The fields of its units' records that front ends read (the paper's tables), declared
  /// beside the code that writes them.
  std::span<const RecordField> record_fields;

  bool uses(Param param) const { return (params & static_cast<uint8_t>(param)) != 0; }
  bool offers(Hook hook) const { return (hooks & static_cast<uint8_t>(hook)) != 0; }
  bool has_profile(Profile profile) const;
  /// The profile a front end uses when none is chosen (the first listed).
  Profile default_profile() const { return profiles.empty() ? Profile::kReference : profiles[0]; }
  /// The paragraph of `profile` (empty when the entry has none).
  std::string_view help_for(Profile profile) const;
};

/// Every method, in menu order.
std::span<const MethodEntry> method_registry();

/// The registry as the page builds its menus and fields from it, a JSON object:
///   methods   [{name, label, help, guide, learns, has_cli, profiles: [names, default first],
///               profile_help: {profile: text}, params: [names], hooks: [names]}]
///   params    [{name, label, help, kind ("count", "number", "seed", "switch"), min, max}]
///   profiles  [{name, caption, help}], in menu order
std::string registry_json();

/// A method of a test's own in the registry while this lives (the recipe for adding a method,
/// proven: every front end's lists come from method_registry()). Not for production methods,
/// which are rows of the table in registry.cpp. Not thread-safe; one at a time.
class TestMethodRegistration {
 public:
  explicit TestMethodRegistration(const MethodEntry& entry);
  TestMethodRegistration(const TestMethodRegistration&) = delete;
  TestMethodRegistration& operator=(const TestMethodRegistration&) = delete;
  ~TestMethodRegistration();
};

/// The entry named `name`; the error lists the names there are.
Result<const MethodEntry*> find_method(std::string_view name);

/// The names of the methods that read `param` (or offer `hook`), e.g. "tabular or dqn".
std::string methods_using(Param param);
std::string methods_offering(Hook hook);

/// The parameters' ranges, and the profile against the entry (errors name the field).
Result<Ok> check_params(const MethodEntry& entry, const MethodParams& params);

/// The method of `entry` for the context (check_params, then the factory).
Result<std::unique_ptr<MethodAdaptor>> make_method(const MethodEntry& entry,
                                                   const MethodContext& context);

/// The epochs a unit of `entry` trains for when MethodParams.epochs is unset: the profile's own
/// budget on `scenario` (nullopt: the method does not learn).
std::optional<int> default_epochs(const MethodEntry& entry, Profile profile,
                                  const Scenario& scenario);

/// The risk weight phi a planner of `entry` uses when MethodParams.phi is unset: the profile's
/// own on `scenario` (the improved profile's is step - capture; nullopt: the method has no phi).
std::optional<double> default_phi(const MethodEntry& entry, Profile profile,
                                  const Scenario& scenario);

/// A comparison's column (`casevac compare`, the page's Compare panel) of `entry` under
/// `profile` on the scenario named `scenario` with adversary keyword `adversary`:
/// "<scenario>/<adversary>/<method>[/<profile>]", the profile only for a method that has profiles.
std::string compare_column_key(std::string_view scenario, std::string_view adversary,
                               const MethodEntry& entry, Profile profile);
/// The name of unit `index` of a comparison's column, "compare/<key>/<index>"; the unit's seed is
/// derive_seed(root seed, name), so the CLI and the page play the same units.
std::string compare_unit_name(std::string_view column_key, int index);

}  // namespace casevac
