#pragma once
/// Process-wide settings that keep numbers independent of the machine.

namespace kinsim {

/// Pins the cache sizes Eigen blocks its matrix products by (32 KiB L1, 1 MiB L2, 32 MiB L3).
/// Eigen reads them from the CPU at run time, and the L1 size sets how a long product such as
/// PCL's Umeyama fit (3 x N times N x 3) is split into partial sums, so the last bits of every
/// point-to-point ICP step depended on the CPU (48 KiB on AMD Zen 5 and Intel Ice Lake, 32 KiB
/// before). Call first thing in main(); KINSIM_EIGEN_CACHE=l1,l2,l3 (bytes) overrides it.
void PinNumerics();

}  // namespace kinsim
