// CiA 402 (IEC 61800-7-201) drive profile: the power-drive state machine seen
// through the statusword (0x6041) and driven by the controlword (0x6040).
//
// Statusword patterns (bits 6 5 3 2 1 0 = switch-on-disabled, quick-stop,
// fault, operation-enabled, switched-on, ready-to-switch-on):
//
//   state                    mask    value
//   Not ready to switch on   0x004F  0x0000
//   Switch on disabled       0x004F  0x0040
//   Ready to switch on       0x006F  0x0021
//   Switched on              0x006F  0x0023
//   Operation enabled        0x006F  0x0027
//   Quick stop active        0x006F  0x0007
//   Fault reaction active    0x004F  0x000F
//   Fault                    0x004F  0x0008
//
// Controlword commands (bits 7 3 2 1 0 = fault reset, enable operation, quick
// stop (active low), enable voltage, switch on); decoded in this order, which
// covers every value:
//
//   bit 7 set                       → fault reset (acts on the RISING EDGE only, in Fault)
//   bit 1 = 0         (0xxx xx0x)   → disable voltage   (e.g. 0x00)
//   bits 2,1 = 0,1    (0xxx x01x)   → quick stop        (e.g. 0x02)
//   bits 2,1,0 = 110  (0xxx x110)   → shutdown          (0x06)
//   bits 3..0 = 0111  (0xxx 0111)   → switch on / disable operation (0x07)
//   bits 3..0 = 1111  (0xxx 1111)   → enable operation  (0x0F)
//
// Transitions (numbers of the standard diagram):
//   0  power on                → Not ready to switch on
//   1  self-test done (auto)   Not ready → Switch on disabled
//   2  shutdown                Switch on disabled → Ready to switch on
//   3  switch on               Ready → Switched on   (enable operation: 3 then 4)
//   4  enable operation        Switched on → Operation enabled
//   5  disable operation       Operation enabled → Switched on
//   6  shutdown                Switched on → Ready
//   7  disable voltage / quick stop   Ready → Switch on disabled
//   8  shutdown                Operation enabled → Ready
//   9  disable voltage         Operation enabled → Switch on disabled
//   10 disable voltage / quick stop   Switched on → Switch on disabled
//   11 quick stop              Operation enabled → Quick stop active
//   12 disable voltage, or the quick-stop ramp finished (auto)
//                              Quick stop active → Switch on disabled
//   13 fault                   any → Fault reaction active
//   14 fault reaction done (auto)     Fault reaction active → Fault
//   15 fault reset (rising edge of bit 7)   Fault → Switch on disabled
//   16 enable operation        Quick stop active → Operation enabled
//                              (only when the drive stays in quick stop, quick_stop_ticks = 0)
// A command that is not a transition of the current state is ignored.
#pragma once

#include <cstdint>

#include "poise/common/fields.hpp"

namespace poise::ethercat {

/// CiA 402 power-drive states (plus kUnknown for a statusword matching no pattern).
enum class Cia402State : std::uint8_t {
  kNotReadyToSwitchOn = 0,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
  kUnknown,
};

/// Controlword commands, as decoded by decodeControlword().
enum class Cia402Command : std::uint8_t {
  kDisableVoltage = 0,
  kQuickStop,
  kShutdown,
  kSwitchOn,          ///< 0x07: also "disable operation" in Operation enabled
  kEnableOperation,   ///< 0x0F
  kFaultReset,        ///< bit 7 set (the drive acts on its rising edge)
};

/// Modes of operation (0x6060) / display (0x6061). Only the cyclic synchronous
/// modes are emulated; kNone (0) means "no mode".
enum class OperationMode : std::int8_t {
  kNone = 0,
  kCyclicSyncPosition = 8,
  kCyclicSyncVelocity = 9,
  kCyclicSyncTorque = 10,
};
/// The modes a configuration names (cst, csp, csv).
inline field::EnumNames<OperationMode> fieldEnumNames(OperationMode) {
  static constexpr field::EnumName<OperationMode> kNames[] = {{OperationMode::kCyclicSyncTorque, "cst"},
                                                              {OperationMode::kCyclicSyncPosition, "csp"},
                                                              {OperationMode::kCyclicSyncVelocity, "csv"}};
  return {kNames, 3};
}

/// Controlword bits and ready-made command words.
namespace controlword {
constexpr std::uint16_t kSwitchOnBit = 1u << 0;
constexpr std::uint16_t kEnableVoltageBit = 1u << 1;
constexpr std::uint16_t kQuickStopBit = 1u << 2;  ///< active low: 0 requests a quick stop
constexpr std::uint16_t kEnableOperationBit = 1u << 3;
constexpr std::uint16_t kFaultResetBit = 1u << 7;
constexpr std::uint16_t kHaltBit = 1u << 8;

constexpr std::uint16_t kShutdown = 0x0006;
constexpr std::uint16_t kSwitchOn = 0x0007;
constexpr std::uint16_t kDisableOperation = 0x0007;
constexpr std::uint16_t kEnableOperation = 0x000F;
constexpr std::uint16_t kDisableVoltage = 0x0000;
constexpr std::uint16_t kQuickStop = 0x0002;
constexpr std::uint16_t kFaultReset = 0x0080;
}  // namespace controlword

/// Statusword bits.
namespace statusword {
constexpr std::uint16_t kReadyToSwitchOnBit = 1u << 0;
constexpr std::uint16_t kSwitchedOnBit = 1u << 1;
constexpr std::uint16_t kOperationEnabledBit = 1u << 2;
constexpr std::uint16_t kFaultBit = 1u << 3;
constexpr std::uint16_t kVoltageEnabledBit = 1u << 4;
constexpr std::uint16_t kQuickStopBit = 1u << 5;  ///< active low: 0 = quick stop active
constexpr std::uint16_t kSwitchOnDisabledBit = 1u << 6;
constexpr std::uint16_t kWarningBit = 1u << 7;
constexpr std::uint16_t kRemoteBit = 1u << 9;
constexpr std::uint16_t kTargetReachedBit = 1u << 10;
constexpr std::uint16_t kInternalLimitBit = 1u << 11;
/// Cyclic modes: "drive follows the command value" (set in Operation enabled).
constexpr std::uint16_t kFollowsCommandBit = 1u << 12;

constexpr std::uint16_t kMaskShort = 0x004F;  ///< Not ready / Switch on disabled / Fault reaction / Fault
constexpr std::uint16_t kMaskLong = 0x006F;   ///< Ready / Switched on / Operation enabled / Quick stop
}  // namespace statusword

const char* to_string(Cia402State s);
const char* to_string(Cia402Command c);

/// Statusword → state (kUnknown if no pattern matches). RT-safe.
Cia402State decodeStatusword(std::uint16_t sw);
/// The state bits of a statusword (bits 0–3, 5, 6 per the table above; bit 4
/// "voltage enabled" where the DC link is on). RT-safe.
std::uint16_t statuswordBits(Cia402State s);
/// Controlword → command (see the file comment for the decode order). RT-safe.
Cia402Command decodeControlword(std::uint16_t cw);
/// True for the modes the emulated drive supports (8, 9, 10).
bool isSupportedMode(std::int8_t mode);

/// Timing of the emulated drive, in ticks (one tick = one update() call).
struct Cia402DriveConfig {
  std::uint32_t init_ticks{1};            ///< Not ready → Switch on disabled after this many ticks (≥ 1)
  std::uint32_t fault_reaction_ticks{1};  ///< Fault reaction active → Fault after this many ticks (0 = immediately)
  /// Quick stop ramp length; after it the drive goes to Switch on disabled
  /// (quick-stop option code 1–3). 0 = stay in Quick stop active until
  /// disable voltage or enable operation (option codes 5–7).
  std::uint32_t quick_stop_ticks{0};
};

/// SLAVE side: the CiA 402 state machine of one emulated servo drive (used by
/// the virtual robot). update() consumes one controlword per bus cycle.
/// Everything except the constructor is RT-safe: no allocation, no exception.
class Cia402Drive {
 public:
  /// Throws std::invalid_argument if config.init_ticks == 0.
  explicit Cia402Drive(const Cia402DriveConfig& config = {});

  /// One cycle: apply the controlword (see the transition table) and the
  /// requested mode of operation (0x6060), advance the automatic transitions.
  /// The mode display follows a supported requested mode; an unsupported one
  /// is ignored (the display keeps the previous mode). Returns the new state.
  Cia402State update(std::uint16_t controlword, std::int8_t mode_of_operation);

  /// Emulator: a fault occurs (transition 13) with the given error code
  /// (0x603F, e.g. 0x2310 over-current). A fault while already in Fault
  /// reaction / Fault only replaces the error code.
  void raiseFault(std::uint16_t error_code);

  Cia402State state() const { return state_; }
  /// State bits + remote (bit 9) + warning/target-reached/follows-command bits.
  std::uint16_t statusword() const;
  std::int8_t modeDisplay() const { return mode_display_; }
  std::uint16_t errorCode() const { return error_code_; }
  /// Torque may be applied (Operation enabled, or Quick stop active ramping).
  bool powerStageEnabled() const {
    return state_ == Cia402State::kOperationEnabled || state_ == Cia402State::kQuickStopActive;
  }
  /// Only Operation enabled follows the cyclic set-points.
  bool followsSetpoints() const { return state_ == Cia402State::kOperationEnabled; }

  void setWarning(bool on) { warning_ = on; }
  void setTargetReached(bool on) { target_reached_ = on; }

  /// Power cycle: back to Not ready to switch on, error code cleared.
  void reset();

 private:
  void enter(Cia402State s);

  Cia402DriveConfig config_;
  Cia402State state_{Cia402State::kNotReadyToSwitchOn};
  std::uint32_t ticks_in_state_{0};
  std::uint16_t last_controlword_{0};
  std::uint16_t error_code_{0};
  std::int8_t mode_display_{0};
  bool warning_{false};
  bool target_reached_{false};
};

/// What the master wants the drive to do.
enum class Cia402Target : std::uint8_t {
  kDisabled = 0,  ///< disable voltage: Switch on disabled (a fault stays latched)
  kEnabled,       ///< Operation enabled, resetting faults automatically if allowed
  kQuickStop,     ///< quick stop (Operation enabled → Quick stop active)
};

struct Cia402MasterConfig {
  /// Send fault resets automatically while the target is kEnabled.
  bool auto_fault_reset{true};
  /// Ticks bit 7 is held high, then low, per fault-reset attempt (≥ 1), so that
  /// every attempt is a clean rising edge even with a bus latency of a few cycles.
  std::uint16_t fault_reset_pulse_ticks{2};
  /// Enable operation only once the mode display equals the requested mode.
  bool wait_for_mode{true};

  template <class V>
  static void fields(V& v) {
    using C = Cia402MasterConfig;
    v("auto_fault_reset", &C::auto_fault_reset, field::any(), "", "send fault resets while the target is enabled");
    v("fault_reset_pulse_ticks", &C::fault_reset_pulse_ticks, field::atLeast(1, "an integer ≥ 1"), "ticks",
      "bit 7 held high, then low, per fault-reset attempt");
    v("wait_for_mode", &C::wait_for_mode, field::any(), "", "enable operation only once the mode display equals the mode");
  }
};

/// MASTER side helper: decides, from the drive's latest statusword, which
/// controlword to send this cycle to reach the target (Operation enabled by
/// default), including fault reset as a rising edge of bit 7 across cycles.
/// All commands it sends are idempotent in the state they are sent from, so a
/// statusword that lags the controlword by a few cycles is harmless.
/// Everything except the constructor is RT-safe.
class Cia402Master {
 public:
  /// Throws std::invalid_argument if config.fault_reset_pulse_ticks == 0.
  explicit Cia402Master(const Cia402MasterConfig& config = {});

  void setTarget(Cia402Target t) { target_ = t; }
  Cia402Target target() const { return target_; }
  /// Requested mode of operation (0x6060), sent every cycle by the application.
  void setMode(OperationMode m) { mode_ = m; }
  OperationMode mode() const { return mode_; }

  /// One cycle: decode the statusword and return the controlword to send.
  /// `mode_display` is the drive's 0x6061 (used when wait_for_mode is set).
  std::uint16_t update(std::uint16_t statusword, std::int8_t mode_display);

  /// Decoded state from the last update().
  Cia402State state() const { return state_; }
  /// Operation enabled and (if wait_for_mode) in the requested mode: the
  /// set-points sent now are followed.
  bool enabled() const { return state_ == Cia402State::kOperationEnabled && mode_ok_; }
  std::uint16_t lastControlword() const { return last_cw_; }
  /// Rising edges of bit 7 sent so far.
  std::uint32_t faultResetsSent() const { return fault_resets_; }

 private:
  Cia402MasterConfig config_;
  Cia402Target target_{Cia402Target::kEnabled};
  OperationMode mode_{OperationMode::kCyclicSyncTorque};
  Cia402State state_{Cia402State::kUnknown};
  std::uint16_t last_cw_{0};
  std::uint16_t pulse_ticks_{0};  // ticks spent in the current high/low phase of the reset pulse
  std::uint32_t fault_resets_{0};
  bool mode_ok_{false};
};

}  // namespace poise::ethercat
