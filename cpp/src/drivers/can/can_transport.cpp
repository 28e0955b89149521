#include "poise/drivers/can/can_transport.hpp"

namespace poise {
namespace can {

const char* to_string(CanStatus s) noexcept {
  switch (s) {
    case CanStatus::kOk: return "ok";
    case CanStatus::kWouldBlock: return "would_block";
    case CanStatus::kNotOpen: return "not_open";
    case CanStatus::kInvalidFrame: return "invalid_frame";
    case CanStatus::kMalformed: return "malformed";
    case CanStatus::kError: return "error";
  }
  return "unknown";
}

}  // namespace can
}  // namespace poise
