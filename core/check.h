#pragma once
/// Errors: bad user input throws InputError (the CLI prints it as one line and exits 2);
/// broken internal invariants abort loudly through KINSIM_DEMAND.

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>

namespace kinsim {

/// Bad user input: a scenario, mesh, CLI argument or file. The message names what and where.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

/// A failure of the environment or a library (Embree, OSMesa, the file system).
class RuntimeError : public std::runtime_error {
 public:
  explicit RuntimeError(const std::string& what) : std::runtime_error(what) {}
};

namespace internal {
[[noreturn]] inline void DemandFailed(const char* cond, const char* file, int line) {
  std::fprintf(stderr, "kinsim: internal error: %s failed at %s:%d\n", cond, file, line);
  std::abort();
}

template <typename... Args>
std::string Concat(const Args&... args) {
  std::ostringstream os;
  (os << ... << args);
  return os.str();
}
}  // namespace internal

}  // namespace kinsim

/// Aborts with file and line when an internal invariant does not hold.
#define KINSIM_DEMAND(cond) \
  ((cond) ? (void)0 : ::kinsim::internal::DemandFailed(#cond, __FILE__, __LINE__))

/// Throws InputError with the concatenated message unless cond holds.
#define KINSIM_THROW_UNLESS(cond, ...) \
  ((cond) ? (void)0 : throw ::kinsim::InputError(::kinsim::internal::Concat(__VA_ARGS__)))
