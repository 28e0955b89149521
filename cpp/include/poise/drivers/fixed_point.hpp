// Fixed-point quantization shared by the sensor frame formats (CAN int16,
// EtherCAT int32): value = raw · lsb, raw rounded to nearest and saturated
// symmetrically at ±max_raw (so −max_raw … +max_raw, never the type's minimum).
#pragma once

#include <cmath>

namespace poise {
namespace drivers {

/// round(x / lsb) clamped to [−max_raw, max_raw]; sets `saturated` when it
/// clamps. `x` must be finite. RT-safe.
inline double roundSaturate(double x, double lsb, double max_raw, bool& saturated) noexcept {
  double r = std::nearbyint(x / lsb);
  if (r > max_raw) {
    r = max_raw;
    saturated = true;
  } else if (r < -max_raw) {
    r = -max_raw;
    saturated = true;
  }
  return r;
}

}  // namespace drivers
}  // namespace poise
