#pragma once
/// The algorithm registry: every variant of every task under `task.method[.variant]`, with its
/// parameters (an Options struct's fields) and a factory. The harness runs what is registered.

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "core/check.h"

namespace kinsim::algorithms {

/// Parameter overrides or values by name. Integers and flags are held as doubles.
using Params = std::map<std::string, double>;

/// One tunable field of an Options struct, for listing and overriding by name.
struct ParamField {
  const char* name;
  std::variant<double*, int*, bool*> value;
  const char* doc;  // one line: meaning, units, range
};

/// The current values of `fields`.
Params ReadParams(const std::vector<ParamField>& fields);
/// Sets `fields` from `overrides`. Throws InputError naming `where` and an unknown key or a
/// non-integer value for an integer field.
void ApplyParams(const std::vector<ParamField>& fields, const Params& overrides, const std::string& where);

/// Base of every task interface; it only makes variants storable side by side.
class Algorithm {
 public:
  virtual ~Algorithm() = default;
};

struct VariantInfo {
  std::string name;         // task.method[.variant], unique
  std::string task;         // the interface it implements: planes, objects, dynamic, track, ...
  std::string description;  // one line
  Params params;            // defaults
  std::map<std::string, std::string> param_docs;
};

class Registry {
 public:
  using Factory = std::function<std::unique_ptr<Algorithm>(const Params& overrides)>;

  /// Adds a variant; its name must be new and start with its task (KINSIM_DEMAND).
  void Add(VariantInfo info, Factory make);
  /// Adds or replaces a variant (tests register deliberately changed ones).
  void Replace(VariantInfo info, Factory make);

  const VariantInfo* Find(const std::string& name) const;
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
template <class Task, class Impl, class Options>
void AddVariant(Registry& registry, const std::string& name, const std::string& description, const Options& defaults) {
  Options probe = defaults;
  VariantInfo info{name, Task::kTask, description, ReadParams(probe.Fields()), {}};
  for (const auto& f : probe.Fields()) info.param_docs[f.name] = f.doc;
  registry.Add(std::move(info), [defaults, name](const Params& overrides) -> std::unique_ptr<Algorithm> {
    Options options = defaults;
    ApplyParams(options.Fields(), overrides, name);
    options.Check();
    return std::make_unique<Impl>(options);
  });
}

/// The registry of every built-in variant (filled on first use).
Registry& GlobalRegistry();

}  // namespace kinsim::algorithms
