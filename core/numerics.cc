#include "core/numerics.h"

#include <Eigen/Core>

#include <cstdio>
#include <cstdlib>

namespace kinsim {

void PinNumerics() {
  std::ptrdiff_t l1 = 32 << 10, l2 = 1 << 20, l3 = 32 << 20;
  if (const char* env = std::getenv("KINSIM_EIGEN_CACHE"); env != nullptr && *env != '\0') {
    long a = 0, b = 0, c = 0;
    if (std::sscanf(env, "%ld,%ld,%ld", &a, &b, &c) == 3 && a > 0 && b > 0 && c > 0) {
      l1 = a;
      l2 = b;
      l3 = c;
    }
  }
  Eigen::setCpuCacheSizes(l1, l2, l3);
}

}  // namespace kinsim
