// CiA 402 state machine — see the header for the statusword/controlword tables
// and the transition numbers. No allocation, no exception after construction.
#include "poise/drivers/ethercat/cia402.hpp"

#include <stdexcept>
#include <string>

namespace poise::ethercat {

const char* to_string(Cia402State s) {
  switch (s) {
    case Cia402State::kNotReadyToSwitchOn: return "not_ready_to_switch_on";
    case Cia402State::kSwitchOnDisabled: return "switch_on_disabled";
    case Cia402State::kReadyToSwitchOn: return "ready_to_switch_on";
    case Cia402State::kSwitchedOn: return "switched_on";
    case Cia402State::kOperationEnabled: return "operation_enabled";
    case Cia402State::kQuickStopActive: return "quick_stop_active";
    case Cia402State::kFaultReactionActive: return "fault_reaction_active";
    case Cia402State::kFault: return "fault";
    case Cia402State::kUnknown: return "unknown";
  }
  return "unknown";
}

const char* to_string(Cia402Command c) {
  switch (c) {
    case Cia402Command::kDisableVoltage: return "disable_voltage";
    case Cia402Command::kQuickStop: return "quick_stop";
    case Cia402Command::kShutdown: return "shutdown";
    case Cia402Command::kSwitchOn: return "switch_on";
    case Cia402Command::kEnableOperation: return "enable_operation";
    case Cia402Command::kFaultReset: return "fault_reset";
  }
  return "unknown";
}

Cia402State decodeStatusword(std::uint16_t sw) {
  using namespace statusword;
  switch (sw & kMaskShort) {
    case 0x0000: return Cia402State::kNotReadyToSwitchOn;
    case 0x0040: return Cia402State::kSwitchOnDisabled;
    case 0x000F: return Cia402State::kFaultReactionActive;
    case 0x0008: return Cia402State::kFault;
    default: break;
  }
  switch (sw & kMaskLong) {
    case 0x0021: return Cia402State::kReadyToSwitchOn;
    case 0x0023: return Cia402State::kSwitchedOn;
    case 0x0027: return Cia402State::kOperationEnabled;
    case 0x0007: return Cia402State::kQuickStopActive;
    default: return Cia402State::kUnknown;
  }
}

std::uint16_t statuswordBits(Cia402State s) {
  using namespace statusword;
  switch (s) {
    case Cia402State::kNotReadyToSwitchOn: return 0x0000;
    case Cia402State::kSwitchOnDisabled: return 0x0040;
    case Cia402State::kReadyToSwitchOn: return 0x0021 | kVoltageEnabledBit;
    case Cia402State::kSwitchedOn: return 0x0023 | kVoltageEnabledBit;
    case Cia402State::kOperationEnabled: return 0x0027 | kVoltageEnabledBit;
    case Cia402State::kQuickStopActive: return 0x0007 | kVoltageEnabledBit;
    case Cia402State::kFaultReactionActive: return 0x000F | kVoltageEnabledBit;
    case Cia402State::kFault: return 0x0008;
    case Cia402State::kUnknown: break;
  }
  return 0x0000;
}

Cia402Command decodeControlword(std::uint16_t cw) {
  if (cw & controlword::kFaultResetBit) return Cia402Command::kFaultReset;
  if (!(cw & controlword::kEnableVoltageBit)) return Cia402Command::kDisableVoltage;
  if (!(cw & controlword::kQuickStopBit)) return Cia402Command::kQuickStop;
  if (!(cw & controlword::kSwitchOnBit)) return Cia402Command::kShutdown;
  if (!(cw & controlword::kEnableOperationBit)) return Cia402Command::kSwitchOn;
  return Cia402Command::kEnableOperation;
}

bool isSupportedMode(std::int8_t mode) {
  return mode == static_cast<std::int8_t>(OperationMode::kCyclicSyncPosition) ||
         mode == static_cast<std::int8_t>(OperationMode::kCyclicSyncVelocity) ||
         mode == static_cast<std::int8_t>(OperationMode::kCyclicSyncTorque);
}

// ---- slave side -------------------------------------------------------------

Cia402Drive::Cia402Drive(const Cia402DriveConfig& config) : config_(config) {
  if (config_.init_ticks == 0)
    throw std::invalid_argument("Cia402DriveConfig.init_ticks = 0: expected >= 1");
}

void Cia402Drive::reset() {
  state_ = Cia402State::kNotReadyToSwitchOn;
  ticks_in_state_ = 0;
  last_controlword_ = 0;
  error_code_ = 0;
  mode_display_ = 0;
  warning_ = false;
  target_reached_ = false;
}

void Cia402Drive::enter(Cia402State s) {
  state_ = s;
  ticks_in_state_ = 0;
}

void Cia402Drive::raiseFault(std::uint16_t error_code) {
  error_code_ = error_code;
  if (state_ == Cia402State::kFaultReactionActive || state_ == Cia402State::kFault) return;
  enter(config_.fault_reaction_ticks == 0 ? Cia402State::kFault : Cia402State::kFaultReactionActive);  // 13 (+14)
}

Cia402State Cia402Drive::update(std::uint16_t cw, std::int8_t mode_of_operation) {
  const bool reset_edge = (cw & controlword::kFaultResetBit) && !(last_controlword_ & controlword::kFaultResetBit);
  last_controlword_ = cw;
  if (isSupportedMode(mode_of_operation)) mode_display_ = mode_of_operation;

  const Cia402Command cmd = decodeControlword(cw);
  using C = Cia402Command;
  using S = Cia402State;
  ++ticks_in_state_;
  switch (state_) {
    case S::kNotReadyToSwitchOn:  // commands are ignored during the self-test
      if (ticks_in_state_ >= config_.init_ticks) enter(S::kSwitchOnDisabled);  // 1
      break;
    case S::kSwitchOnDisabled:
      if (cmd == C::kShutdown) enter(S::kReadyToSwitchOn);  // 2
      break;
    case S::kReadyToSwitchOn:
      if (cmd == C::kSwitchOn) enter(S::kSwitchedOn);                 // 3
      else if (cmd == C::kEnableOperation) enter(S::kOperationEnabled);  // 3 + 4
      else if (cmd == C::kDisableVoltage || cmd == C::kQuickStop) enter(S::kSwitchOnDisabled);  // 7
      break;
    case S::kSwitchedOn:
      if (cmd == C::kEnableOperation) enter(S::kOperationEnabled);  // 4
      else if (cmd == C::kShutdown) enter(S::kReadyToSwitchOn);     // 6
      else if (cmd == C::kDisableVoltage || cmd == C::kQuickStop) enter(S::kSwitchOnDisabled);  // 10
      break;
    case S::kOperationEnabled:
      if (cmd == C::kSwitchOn) enter(S::kSwitchedOn);               // 5 (disable operation)
      else if (cmd == C::kShutdown) enter(S::kReadyToSwitchOn);     // 8
      else if (cmd == C::kDisableVoltage) enter(S::kSwitchOnDisabled);  // 9
      else if (cmd == C::kQuickStop) enter(S::kQuickStopActive);    // 11
      break;
    case S::kQuickStopActive:
      if (cmd == C::kDisableVoltage) enter(S::kSwitchOnDisabled);  // 12
      else if (config_.quick_stop_ticks == 0 && cmd == C::kEnableOperation) enter(S::kOperationEnabled);  // 16
      else if (config_.quick_stop_ticks > 0 && ticks_in_state_ >= config_.quick_stop_ticks)
        enter(S::kSwitchOnDisabled);  // 12 (ramp finished)
      break;
    case S::kFaultReactionActive:
      if (ticks_in_state_ >= config_.fault_reaction_ticks) enter(S::kFault);  // 14
      break;
    case S::kFault:
      if (reset_edge) {  // 15
        error_code_ = 0;
        enter(S::kSwitchOnDisabled);
      }
      break;
    case S::kUnknown:
      enter(S::kNotReadyToSwitchOn);
      break;
  }
  return state_;
}

std::uint16_t Cia402Drive::statusword() const {
  std::uint16_t sw = statuswordBits(state_) | statusword::kRemoteBit;
  if (warning_) sw |= statusword::kWarningBit;
  if (target_reached_) sw |= statusword::kTargetReachedBit;
  if (state_ == Cia402State::kOperationEnabled && isSupportedMode(mode_display_))
    sw |= statusword::kFollowsCommandBit;
  return sw;
}

// ---- master side ------------------------------------------------------------

Cia402Master::Cia402Master(const Cia402MasterConfig& config) : config_(config) {
  if (config_.fault_reset_pulse_ticks == 0)
    throw std::invalid_argument("Cia402MasterConfig.fault_reset_pulse_ticks = 0: expected >= 1");
  pulse_ticks_ = config_.fault_reset_pulse_ticks;
}

std::uint16_t Cia402Master::update(std::uint16_t sw, std::int8_t mode_display) {
  using S = Cia402State;
  namespace cw = controlword;
  state_ = decodeStatusword(sw);
  mode_ok_ = !config_.wait_for_mode || mode_display == static_cast<std::int8_t>(mode_);
  std::uint16_t out = cw::kDisableVoltage;

  if (state_ == S::kFault) {
    if (target_ == Cia402Target::kEnabled && config_.auto_fault_reset) {
      // Square wave on bit 7: high for N ticks, low for N ticks; the first
      // tick in Fault (pulse_ticks_ primed to N, bit 7 low) is already an edge.
      const bool high = last_cw_ & cw::kFaultResetBit;
      if (++pulse_ticks_ >= config_.fault_reset_pulse_ticks) {
        pulse_ticks_ = 0;
        out = high ? cw::kDisableVoltage : cw::kFaultReset;
        if (!high) ++fault_resets_;
      } else {
        out = high ? cw::kFaultReset : cw::kDisableVoltage;
      }
    }
    last_cw_ = out;
    return out;
  }
  // Outside Fault, bit 7 is always low; prime the next reset pulse.
  pulse_ticks_ = config_.fault_reset_pulse_ticks;

  switch (target_) {
    case Cia402Target::kDisabled:
      out = cw::kDisableVoltage;
      break;
    case Cia402Target::kQuickStop:
      out = cw::kQuickStop;
      break;
    case Cia402Target::kEnabled:
      switch (state_) {
        case S::kSwitchOnDisabled: out = cw::kShutdown; break;
        case S::kReadyToSwitchOn: out = cw::kSwitchOn; break;
        case S::kSwitchedOn: out = mode_ok_ ? cw::kEnableOperation : cw::kSwitchOn; break;
        case S::kOperationEnabled: out = cw::kEnableOperation; break;
        // Leave a quick stop through Switch on disabled (works for every
        // quick-stop option code), then run the sequence again.
        case S::kQuickStopActive: out = cw::kDisableVoltage; break;
        default: out = cw::kDisableVoltage; break;  // not ready, fault reaction, unknown: wait
      }
      break;
  }
  last_cw_ = out;
  return out;
}

}  // namespace poise::ethercat
