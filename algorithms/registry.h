#pragma once
/// The algorithm registry: every variant of every task under `task.method[.variant]`, with its
/// parameters (an Options struct's fields) and a factory. The harness runs what is registered.

#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "core/check.h"

namespace kinsim::algorithms {

/// An option's value: a number (integers and flags included) or a string (an enum's name).
using ParamValue = std::variant<double, std::string>;
/// Option values or overrides by name.
using Params = std::map<std::string, ParamValue>;

/// The values a number or integer option may take: [lo, hi], either end open or unbounded.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  bool Holds(double x) const { return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi); }
  bool bounded_below() const { return lo > -std::numeric_limits<double>::infinity(); }
  /// "> 0", ">= 1", "[0, 1]", "(0, 90]", or "any".
  std::string Text() const;
};
inline Range AtLeast(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }
inline Range Above(double lo) { return {lo, std::numeric_limits<double>::infinity(), true, false}; }
inline Range In(double lo, double hi) { return {lo, hi, false, false}; }
inline Range InOpenClosed(double lo, double hi) { return {lo, hi, true, false}; }
inline Range InOpen(double lo, double hi) { return {lo, hi, true, true}; }

/// An integer option whose values have names (a method, a stage variant): set by name.
struct EnumRef {
  int* value;
  std::vector<std::pair<std::string, int>> names;
};

/// One option of an Options struct, described once: its name, the member it sets (a number,
/// an integer, a flag, an enum or a string), a line of doc (meaning and units) and, for
/// numbers and integers, its range. Parsing, range checks, `kinsim list algorithms` and the
/// report's `params` all come from it; an Options' Check() holds only what ties options together.
struct ParamField {
  const char* name;
  std::variant<double*, int*, bool*, EnumRef, std::string*> value;
  const char* doc;
  Range range = {};
};

/// What `kinsim list algorithms` and the conformance suite know of an option.
struct ParamSpec {
  std::string type;                  // number, integer, flag, enum or string
  Range range;                       // number and integer
  std::vector<std::string> choices;  // enum
  std::string doc;
};

/// The current values of `fields` (an enum by its name).
Params ReadParams(const std::vector<ParamField>& fields);
/// Sets `fields` from `overrides`, then checks every field against its range. Throws InputError
/// naming `where` (the variant), the option and the value: an unknown option, a string where a
/// number is due (or the reverse), a non-integer for an integer, an unknown enum name, a value
/// out of range.
void ApplyParams(const std::vector<ParamField>& fields, const Params& overrides, const std::string& where);
/// A value as the command line gives it: a number when the whole text is one, else the text.
ParamValue ParseParamValue(const std::string& text);
/// "0.03", "ransac", ... as reports and listings print a value.
std::string ParamText(const ParamValue& value);

/// Base of every task interface; it only makes variants storable side by side.
class Algorithm {
 public:
  virtual ~Algorithm() = default;
};

struct VariantInfo {
  std::string name;         // task.method[.variant], unique
  std::string task;         // the interface it implements: planes, objects, dynamic, track, ...
  std::string description;  // one line
  Params params;            // the options' defaults
  std::map<std::string, ParamSpec> param_specs;
  /// Settings of the problem the harness poses this variant, not options of the algorithm
  /// (pose: the degrees of freedom searched, "dof").
  Params problem;
};

class Registry {
 public:
  using Factory = std::function<std::unique_ptr<Algorithm>(const Params& overrides)>;

  /// Adds a variant; its name must be new and start with its task (KINSIM_DEMAND).
  void Add(VariantInfo info, Factory make);
  /// Adds or replaces a variant (tests register deliberately changed ones).
  void Replace(VariantInfo info, Factory make);

  const VariantInfo* Find(const std::string& name) const;
  /// This registry with `option = value` set on every variant matching `glob` (its listed
  /// params show the value). Throws InputError naming the variant, the option and the value
  /// when a matching variant rejects it (unknown option, wrong type, out of range), or when
  /// the glob matches nothing.
  Registry WithSetting(const std::string& glob, const std::string& option, const ParamValue& value) const;
  /// Variants whose name matches the glob (* and ?), in name order.
  std::vector<const VariantInfo*> Match(const std::string& glob) const;
  std::vector<const VariantInfo*> All() const { return Match("*"); }

  /// Builds a variant with parameter overrides. Throws InputError for an unknown name or a bad
  /// parameter (the Options' Check()).
  std::unique_ptr<Algorithm> Make(const std::string& name, const Params& overrides = {}) const;
  /// As Make, as the task interface `T` (whose kTask names the task).
  template <class T>
  std::unique_ptr<T> MakeAs(const std::string& name, const Params& overrides = {}) const {
    const VariantInfo* info = Find(name);
    KINSIM_THROW_UNLESS(info != nullptr, "unknown algorithm '", name, "'");
    KINSIM_THROW_UNLESS(info->task == T::kTask, "algorithm '", name, "' is a ", info->task, " variant, not ", T::kTask);
    return std::unique_ptr<T>(static_cast<T*>(Make(name, overrides).release()));
  }

 private:
  struct Entry {
    VariantInfo info;
    Factory make;
  };
  std::map<std::string, Entry> entries_;
};

/// True when `text` matches `glob` (* any run, ? one character).
bool GlobMatch(const std::string& glob, const std::string& text);

/// Registers an implementation `Impl(const Options&)` of task interface `Task` with the given
/// defaults; overrides are applied to a copy of them and checked (Options::Check throws).
/// Runs `check` (an Options' Check()), its InputError prefixed with the variant's name.
void CheckAs(const std::string& variant, const std::function<void()>& check);

/// The specs of `fields`, by name.
std::map<std::string, ParamSpec> SpecsOf(const std::vector<ParamField>& fields);

template <class Task, class Impl, class Options>
void AddVariant(Registry& registry, const std::string& name, const std::string& description, const Options& defaults,
                Params problem = {}) {
  Options probe = defaults;
  ApplyParams(probe.Fields(), {}, name);  // the defaults are in range
  CheckAs(name, [&] { probe.Check(); });
  VariantInfo info{name, Task::kTask, description, ReadParams(probe.Fields()), SpecsOf(probe.Fields()), std::move(problem)};
  registry.Add(std::move(info), [defaults, name](const Params& overrides) -> std::unique_ptr<Algorithm> {
    Options options = defaults;
    ApplyParams(options.Fields(), overrides, name);
    CheckAs(name, [&] { options.Check(); });
    return std::make_unique<Impl>(options);
  });
}

/// The registry of every built-in variant (filled on first use).
Registry& GlobalRegistry();

}  // namespace kinsim::algorithms
