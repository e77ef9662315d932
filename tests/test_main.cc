// GoogleTest main for kinsim: tests draw from seeded RNGs of their own, never from a global one.
#include <gtest/gtest.h>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
