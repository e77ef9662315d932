#include "algorithms/registry.h"

#include <cmath>

namespace kinsim::algorithms {

Params ReadParams(const std::vector<ParamField>& fields) {
  Params out;
  for (const auto& f : fields) {
    std::visit([&](auto* p) { out[f.name] = static_cast<double>(*p); }, f.value);
  }
  return out;
}

void ApplyParams(const std::vector<ParamField>& fields, const Params& overrides, const std::string& where) {
  for (const auto& [key, value] : overrides) {
    const ParamField* field = nullptr;
    for (const auto& f : fields)
      if (key == f.name) field = &f;
    KINSIM_THROW_UNLESS(field != nullptr, where, ": unknown parameter '", key, "'");
    KINSIM_THROW_UNLESS(std::isfinite(value), where, ": parameter ", key, " = ", value, " is not finite");
    if (auto* d = std::get_if<double*>(&field->value)) {
      **d = value;
    } else if (auto* i = std::get_if<int*>(&field->value)) {
      KINSIM_THROW_UNLESS(value == std::floor(value) && std::abs(value) < 2e9, where, ": parameter ", key, " = ",
                          value, " is not an integer");
      **i = static_cast<int>(value);
    } else {
      KINSIM_THROW_UNLESS(value == 0 || value == 1, where, ": parameter ", key, " = ", value, " is not 0 or 1");
      **std::get_if<bool*>(&field->value) = value != 0;
    }
  }
}

void Registry::Add(VariantInfo info, Factory make) {
  KINSIM_DEMAND(entries_.count(info.name) == 0);
  Replace(std::move(info), std::move(make));
}

void Registry::Replace(VariantInfo info, Factory make) {
  KINSIM_DEMAND(info.name.rfind(info.task + ".", 0) == 0);
  const std::string name = info.name;
  entries_[name] = Entry{std::move(info), std::move(make)};
}

const VariantInfo* Registry::Find(const std::string& name) const {
  const auto it = entries_.find(name);
  return it == entries_.end() ? nullptr : &it->second.info;
}

std::vector<const VariantInfo*> Registry::Match(const std::string& glob) const {
  std::vector<const VariantInfo*> out;
  for (const auto& [name, entry] : entries_)
    if (GlobMatch(glob, name)) out.push_back(&entry.info);
  return out;
}

std::unique_ptr<Algorithm> Registry::Make(const std::string& name, const Params& overrides) const {
  const auto it = entries_.find(name);
  KINSIM_THROW_UNLESS(it != entries_.end(), "unknown algorithm '", name, "' (see kinsim list algorithms)");
  return it->second.make(overrides);
}

bool GlobMatch(const std::string& glob, const std::string& text) {
  // Iterative matcher with one backtrack point for the last '*'.
  size_t g = 0, t = 0, star = std::string::npos, mark = 0;
  while (t < text.size()) {
    if (g < glob.size() && (glob[g] == '?' || glob[g] == text[t])) {
      ++g, ++t;
    } else if (g < glob.size() && glob[g] == '*') {
      star = g++, mark = t;
    } else if (star != std::string::npos) {
      g = star + 1, t = ++mark;
    } else {
      return false;
    }
  }
  while (g < glob.size() && glob[g] == '*') ++g;
  return g == glob.size();
}

}  // namespace kinsim::algorithms
