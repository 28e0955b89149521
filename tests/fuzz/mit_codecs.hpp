// The two MIT-mode motors both MIT harnesses decode for: the default
// (mini-cheetah) ranges, and asymmetric ranges with an 8-bit id near the top.
#pragma once

#include <cmath>

#include "poise/drivers/can/mit_protocol.hpp"

namespace poise::fuzz {

inline const can::MitMotorCodec& mitCodec(int k) {
  static const can::MitMotorCodec a(3, can::MitMotorLimits{});
  static const can::MitMotorCodec b(0xFE, can::MitMotorLimits{-3.0, 7.0, -1.0, 40.0, 1000.0, 0.5, -150.0, 20.0});
  return k == 0 ? a : b;
}

/// Finite and inside [lo, hi].
inline bool within(double x, double lo, double hi) { return std::isfinite(x) && x >= lo && x <= hi; }

}  // namespace poise::fuzz
