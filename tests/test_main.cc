// GoogleTest main for kinsim: tests draw from seeded RNGs of their own, never from a global one,
// and run with the numerics kinsim's main pins (core/numerics.h).
#include <gtest/gtest.h>

#include "core/numerics.h"

int main(int argc, char** argv) {
  kinsim::PinNumerics();
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
