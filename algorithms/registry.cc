#include "algorithms/registry.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace kinsim::algorithms {

std::string Range::Text() const {
  std::ostringstream out;
  out.precision(10);
  const bool below = bounded_below(), above = hi < std::numeric_limits<double>::infinity();
  if (below && above) {
    out << (lo_open ? '(' : '[') << lo << ", " << hi << (hi_open ? ')' : ']');
  } else if (below) {
    out << (lo_open ? "> " : ">= ") << lo;
  } else if (above) {
    out << (hi_open ? "< " : "<= ") << hi;
  } else {
    out << "any";
  }
  return out.str();
}

namespace {

std::string Choices(const EnumRef& e) {
  std::string out;
  for (const auto& [n, v] : e.names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

template <class... F>
struct Overload : F... {
  using F::operator()...;
};
template <class... F>
Overload(F...) -> Overload<F...>;

}  // namespace

Params ReadParams(const std::vector<ParamField>& fields) {
  Params out;
  for (const auto& f : fields) {
    std::visit(Overload{[&](const EnumRef& e) {
                          std::string name = "?";
                          for (const auto& [n, v] : e.names)
                            if (v == *e.value) name = n;
                          out[f.name] = name;
                        },
                        [&](std::string* p) { out[f.name] = *p; },
                        [&](auto* p) { out[f.name] = static_cast<double>(*p); }},
               f.value);
  }
  return out;
}

std::map<std::string, ParamSpec> SpecsOf(const std::vector<ParamField>& fields) {
  std::map<std::string, ParamSpec> out;
  for (const auto& f : fields) {
    ParamSpec spec{"", f.range, {}, f.doc};
    std::visit(Overload{[&](double*) { spec.type = "number"; }, [&](int*) { spec.type = "integer"; },
                        [&](bool*) { spec.type = "flag"; }, [&](std::string*) { spec.type = "string"; },
                        [&](const EnumRef& e) {
                          spec.type = "enum";
                          for (const auto& [n, v] : e.names) spec.choices.push_back(n);
                        }},
               f.value);
    out[f.name] = std::move(spec);
  }
  return out;
}

void ApplyParams(const std::vector<ParamField>& fields, const Params& overrides, const std::string& where) {
  for (const auto& [key, value] : overrides) {
    const ParamField* field = nullptr;
    for (const auto& f : fields)
      if (key == f.name) field = &f;
    KINSIM_THROW_UNLESS(field != nullptr, where, ": unknown parameter '", key, "' (= ", ParamText(value), "; see kinsim list algorithms)");
    const std::string prefix = where + ": option " + key + " = " + ParamText(value);
    const double* number = std::get_if<double>(&value);
    const std::string* text = std::get_if<std::string>(&value);
    std::visit(Overload{[&](double* d) {
                          KINSIM_THROW_UNLESS(number, prefix, " is not a number");
                          KINSIM_THROW_UNLESS(std::isfinite(*number), prefix, " is not finite");
                          *d = *number;
                        },
                        [&](int* i) {
                          KINSIM_THROW_UNLESS(number, prefix, " is not an integer");
                          KINSIM_THROW_UNLESS(*number == std::floor(*number) && std::abs(*number) < 2e9, prefix,
                                              " is not an integer");
                          *i = static_cast<int>(*number);
                        },
                        [&](bool* b) {
                          KINSIM_THROW_UNLESS(number && (*number == 0 || *number == 1), prefix, " is not 0 or 1");
                          *b = *number != 0;
                        },
                        [&](std::string* p) {
                          KINSIM_THROW_UNLESS(text, prefix, " is not a string");
                          *p = *text;
                        },
                        [&](const EnumRef& e) {
                          KINSIM_THROW_UNLESS(text, prefix, " is not one of ", Choices(e));
                          const auto it = std::find_if(e.names.begin(), e.names.end(),
                                                       [&](const auto& n) { return n.first == *text; });
                          KINSIM_THROW_UNLESS(it != e.names.end(), prefix, " is not one of ", Choices(e));
                          *e.value = it->second;
                        }},
               field->value);
  }
  for (const auto& f : fields) {
    double x = 0;
    if (auto* d = std::get_if<double*>(&f.value)) {
      x = **d;
    } else if (auto* i = std::get_if<int*>(&f.value)) {
      x = **i;
    } else {
      continue;
    }
    KINSIM_THROW_UNLESS(f.range.Holds(x), where, ": option ", f.name, " = ", x, " must be ", f.range.Text());
  }
}

ParamValue ParseParamValue(const std::string& text) {
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);
  if (!text.empty() && end == text.c_str() + text.size() && !std::isspace(static_cast<unsigned char>(text[0]))) return x;
  return text;
}

std::string ParamText(const ParamValue& value) {
  if (const auto* s = std::get_if<std::string>(&value)) return "'" + *s + "'";
  std::ostringstream out;
  out.precision(10);
  out << std::get<double>(value);
  return out.str();
}

void CheckAs(const std::string& variant, const std::function<void()>& check) {
  try {
    check();
  } catch (const InputError& e) {
    throw InputError(variant + ": " + e.what());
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

Registry Registry::WithSetting(const std::string& glob, const std::string& option, const ParamValue& value) const {
  Registry out = *this;
  int matched = 0;
  for (auto& [name, entry] : out.entries_) {
    if (!GlobMatch(glob, name)) continue;
    ++matched;
    Factory base = entry.make;
    entry.make = [base, option, value](const Params& overrides) {
      Params merged = overrides;
      merged.emplace(option, value);  // a per-call override wins
      return base(merged);
    };
    entry.make({});  // the variant accepts it (throws InputError naming it otherwise)
    entry.info.params[option] = value;
  }
  KINSIM_THROW_UNLESS(matched > 0, "--set ", glob, ":", option, ": '", glob, "' matches no registered algorithm");
  return out;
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
