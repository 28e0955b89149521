// CiA 402: every transition of the standard state diagram on the emulated
// drive (legal and ignored commands from every state), statusword patterns,
// fault / fault reset (edge, not level), quick stop, modes of operation, and
// the master helper driving a drive through a bus with latency.
#define BOOST_TEST_MODULE cia402
#include <boost/test/unit_test.hpp>

#include <atomic>
#include <cstdlib>
#include <deque>
#include <new>
#include <ostream>
#include <stdexcept>
#include <string>

#include "poise/drivers/ethercat/cia402.hpp"

#include "support/allocation_counter.hpp"

using poise::test::heapAllocations;

namespace poise::ethercat {
std::ostream& operator<<(std::ostream& os, Cia402State s) { return os << to_string(s); }
std::ostream& operator<<(std::ostream& os, Cia402Command c) { return os << to_string(c); }
}  // namespace poise::ethercat

using namespace poise::ethercat;
using S = Cia402State;
namespace cw = controlword;

namespace {

constexpr std::int8_t kCst = static_cast<std::int8_t>(OperationMode::kCyclicSyncTorque);
constexpr std::int8_t kCsp = static_cast<std::int8_t>(OperationMode::kCyclicSyncPosition);
constexpr std::int8_t kCsv = static_cast<std::int8_t>(OperationMode::kCyclicSyncVelocity);

// Brings a fresh drive to `target` through the standard path.
void driveTo(Cia402Drive& d, S target) {
  d.reset();
  d.update(cw::kDisableVoltage, kCst);  // init_ticks = 1: Not ready → Switch on disabled
  BOOST_REQUIRE_EQUAL(d.state(), S::kSwitchOnDisabled);
  if (target == S::kSwitchOnDisabled) return;
  if (target == S::kFault) {
    d.raiseFault(0x2310);
    for (int i = 0; i < 10 && d.state() != S::kFault; ++i) d.update(cw::kDisableVoltage, kCst);
    BOOST_REQUIRE_EQUAL(d.state(), S::kFault);
    return;
  }
  d.update(cw::kShutdown, kCst);
  if (target == S::kReadyToSwitchOn) return;
  d.update(cw::kSwitchOn, kCst);
  if (target == S::kSwitchedOn) return;
  d.update(cw::kEnableOperation, kCst);
  if (target == S::kOperationEnabled) return;
  BOOST_REQUIRE(target == S::kQuickStopActive);
  d.update(cw::kQuickStop, kCst);
  BOOST_REQUIRE_EQUAL(d.state(), S::kQuickStopActive);
}

}  // namespace

BOOST_AUTO_TEST_CASE(statusword_patterns_decode) {
  // (state, mask, value) from the CiA 402 table.
  struct Row { S s; std::uint16_t mask, value; };
  const Row rows[] = {
      {S::kNotReadyToSwitchOn, 0x4F, 0x00}, {S::kSwitchOnDisabled, 0x4F, 0x40}, {S::kReadyToSwitchOn, 0x6F, 0x21},
      {S::kSwitchedOn, 0x6F, 0x23},         {S::kOperationEnabled, 0x6F, 0x27}, {S::kQuickStopActive, 0x6F, 0x07},
      {S::kFaultReactionActive, 0x4F, 0x0F}, {S::kFault, 0x4F, 0x08}};
  for (const Row& r : rows) {
    BOOST_TEST_CONTEXT(to_string(r.s)) {
      BOOST_TEST((statuswordBits(r.s) & r.mask) == r.value);
      // Any value of the don't-care bits decodes to the same state.
      for (unsigned x = 0; x < 0x10000; x += 0x1F) {
        const std::uint16_t sw = static_cast<std::uint16_t>((x & ~r.mask) | r.value);
        if (decodeStatusword(sw) != r.s) {
          BOOST_ERROR("statusword 0x" << std::hex << sw << " decoded as " << decodeStatusword(sw));
          break;
        }
      }
    }
  }
  // Patterns that match no state.
  BOOST_TEST(decodeStatusword(0x0001) == S::kUnknown);
  BOOST_TEST(decodeStatusword(0x0027 & ~0x0001) == S::kUnknown);  // 0x26
  BOOST_TEST(decodeStatusword(0x0003) == S::kUnknown);
}

BOOST_AUTO_TEST_CASE(controlword_decode) {
  BOOST_TEST(decodeControlword(0x0006) == Cia402Command::kShutdown);
  BOOST_TEST(decodeControlword(0x000E) == Cia402Command::kShutdown);  // bit 3 is don't-care in shutdown
  BOOST_TEST(decodeControlword(0x0007) == Cia402Command::kSwitchOn);
  BOOST_TEST(decodeControlword(0x000F) == Cia402Command::kEnableOperation);
  BOOST_TEST(decodeControlword(0x0000) == Cia402Command::kDisableVoltage);
  BOOST_TEST(decodeControlword(0x000D) == Cia402Command::kDisableVoltage);  // bit 1 clear wins
  BOOST_TEST(decodeControlword(0x0002) == Cia402Command::kQuickStop);
  BOOST_TEST(decodeControlword(0x000B) == Cia402Command::kQuickStop);
  BOOST_TEST(decodeControlword(0x0080) == Cia402Command::kFaultReset);
  BOOST_TEST(decodeControlword(0x008F) == Cia402Command::kFaultReset);
  BOOST_TEST(decodeControlword(0x010F) == Cia402Command::kEnableOperation);  // halt bit does not change the state command
}

BOOST_AUTO_TEST_CASE(power_on_and_self_test) {
  Cia402Drive d(Cia402DriveConfig{3, 1, 0});
  BOOST_TEST(d.state() == S::kNotReadyToSwitchOn);
  BOOST_TEST(decodeStatusword(d.statusword()) == S::kNotReadyToSwitchOn);
  // Commands during the self-test are ignored (transition 1 is automatic).
  BOOST_TEST(d.update(cw::kShutdown, kCst) == S::kNotReadyToSwitchOn);
  BOOST_TEST(d.update(cw::kEnableOperation, kCst) == S::kNotReadyToSwitchOn);
  BOOST_TEST(d.update(cw::kShutdown, kCst) == S::kSwitchOnDisabled);  // 1 (the command of that tick is not applied)
  BOOST_TEST(d.update(cw::kShutdown, kCst) == S::kReadyToSwitchOn);   // 2
  BOOST_TEST(d.statusword() & statusword::kRemoteBit);
}

// The whole diagram: every command from every state, with the expected result
// (same state = the command is ignored / not a transition of that state).
BOOST_AUTO_TEST_CASE(transition_table_every_state_every_command) {
  const std::uint16_t cmds[] = {cw::kDisableVoltage, cw::kQuickStop, cw::kShutdown, cw::kSwitchOn,
                                cw::kEnableOperation, cw::kFaultReset};
  const char* cmd_names[] = {"disable_voltage", "quick_stop", "shutdown", "switch_on", "enable_operation", "fault_reset"};
  struct Row { S from; S to[6]; };
  const Row table[] = {
      //                      DV                    QS                    SD                    SO / DO               EO                    FR
      {S::kSwitchOnDisabled, {S::kSwitchOnDisabled, S::kSwitchOnDisabled, S::kReadyToSwitchOn, S::kSwitchOnDisabled, S::kSwitchOnDisabled, S::kSwitchOnDisabled}},
      {S::kReadyToSwitchOn,  {S::kSwitchOnDisabled, S::kSwitchOnDisabled, S::kReadyToSwitchOn, S::kSwitchedOn,       S::kOperationEnabled, S::kReadyToSwitchOn}},
      {S::kSwitchedOn,       {S::kSwitchOnDisabled, S::kSwitchOnDisabled, S::kReadyToSwitchOn, S::kSwitchedOn,       S::kOperationEnabled, S::kSwitchedOn}},
      {S::kOperationEnabled, {S::kSwitchOnDisabled, S::kQuickStopActive,  S::kReadyToSwitchOn, S::kSwitchedOn,       S::kOperationEnabled, S::kOperationEnabled}},
      {S::kQuickStopActive,  {S::kSwitchOnDisabled, S::kQuickStopActive,  S::kQuickStopActive, S::kQuickStopActive,  S::kOperationEnabled, S::kQuickStopActive}},
      {S::kFault,            {S::kFault,            S::kFault,            S::kFault,           S::kFault,            S::kFault,            S::kSwitchOnDisabled}},
  };
  Cia402Drive d;
  int checked = 0;
  for (const Row& r : table) {
    for (int c = 0; c < 6; ++c) {
      BOOST_TEST_CONTEXT(to_string(r.from) << " + " << cmd_names[c]) {
        driveTo(d, r.from);
        BOOST_REQUIRE_EQUAL(d.state(), r.from);
        // The previous controlword of driveTo has bit 7 low, so 0x80 is an edge.
        BOOST_TEST(d.update(cmds[c], kCst) == r.to[c]);
        BOOST_TEST(decodeStatusword(d.statusword()) == r.to[c]);
        ++checked;
      }
    }
  }
  BOOST_TEST(checked == 36);
}

BOOST_AUTO_TEST_CASE(statusword_bits_per_state) {
  Cia402Drive d;
  driveTo(d, S::kSwitchOnDisabled);
  BOOST_TEST((d.statusword() & 0x4F) == 0x40);
  BOOST_TEST(!(d.statusword() & statusword::kVoltageEnabledBit));
  driveTo(d, S::kReadyToSwitchOn);
  BOOST_TEST((d.statusword() & 0x6F) == 0x21);
  BOOST_TEST(d.statusword() & statusword::kVoltageEnabledBit);
  driveTo(d, S::kSwitchedOn);
  BOOST_TEST((d.statusword() & 0x6F) == 0x23);
  driveTo(d, S::kOperationEnabled);
  BOOST_TEST((d.statusword() & 0x6F) == 0x27);
  BOOST_TEST(d.statusword() & statusword::kFollowsCommandBit);
  BOOST_TEST(d.followsSetpoints());
  BOOST_TEST(d.powerStageEnabled());
  driveTo(d, S::kQuickStopActive);
  BOOST_TEST((d.statusword() & 0x6F) == 0x07);
  BOOST_TEST(!(d.statusword() & statusword::kQuickStopBit));  // active low
  BOOST_TEST(!d.followsSetpoints());
  BOOST_TEST(d.powerStageEnabled());
  driveTo(d, S::kFault);
  BOOST_TEST((d.statusword() & 0x4F) == 0x08);
  d.setWarning(true);
  d.setTargetReached(true);
  BOOST_TEST(d.statusword() & statusword::kWarningBit);
  BOOST_TEST(d.statusword() & statusword::kTargetReachedBit);
  BOOST_TEST(decodeStatusword(d.statusword()) == S::kFault);  // bit 7 does not disturb the pattern
}

BOOST_AUTO_TEST_CASE(fault_from_every_state) {
  const S states[] = {S::kSwitchOnDisabled, S::kReadyToSwitchOn, S::kSwitchedOn, S::kOperationEnabled,
                      S::kQuickStopActive};
  Cia402Drive d(Cia402DriveConfig{1, 2, 0});
  for (S s : states) {
    BOOST_TEST_CONTEXT(to_string(s)) {
      driveTo(d, s);
      d.raiseFault(0x7500);  // 13
      BOOST_TEST(d.state() == S::kFaultReactionActive);
      BOOST_TEST((d.statusword() & 0x4F) == 0x0F);
      BOOST_TEST(d.errorCode() == 0x7500);
      // Commands are ignored during the fault reaction; it lasts 2 ticks (14).
      BOOST_TEST(d.update(cw::kEnableOperation, kCst) == S::kFaultReactionActive);
      BOOST_TEST(d.update(cw::kFaultReset, kCst) == S::kFault);  // the edge during the reaction is lost
      BOOST_TEST(d.update(cw::kFaultReset, kCst) == S::kFault);  // level: no reset
      BOOST_TEST(d.update(cw::kDisableVoltage, kCst) == S::kFault);
      BOOST_TEST(d.update(cw::kFaultReset, kCst) == S::kSwitchOnDisabled);  // 15 on the edge
      BOOST_TEST(d.errorCode() == 0);
    }
  }
  // A second fault while in Fault replaces the code, state unchanged.
  driveTo(d, S::kFault);
  d.raiseFault(0x4310);
  BOOST_TEST(d.state() == S::kFault);
  BOOST_TEST(d.errorCode() == 0x4310);
  // fault_reaction_ticks = 0: straight to Fault.
  Cia402Drive quick(Cia402DriveConfig{1, 0, 0});
  driveTo(quick, S::kOperationEnabled);
  quick.raiseFault(1);
  BOOST_TEST(quick.state() == S::kFault);
}

BOOST_AUTO_TEST_CASE(fault_reset_is_an_edge_not_a_level) {
  Cia402Drive d;
  driveTo(d, S::kOperationEnabled);
  // Bit 7 high already before the fault (ignored in Operation enabled) ...
  BOOST_TEST(d.update(cw::kFaultReset | cw::kEnableOperation, kCst) == S::kOperationEnabled);
  d.raiseFault(0x2310);
  for (int i = 0; i < 10; ++i) d.update(cw::kFaultReset | cw::kEnableOperation, kCst);
  // ... held high through the fault: no edge, no reset.
  BOOST_TEST(d.state() == S::kFault);
  d.update(cw::kEnableOperation, kCst);  // bit 7 low (still Fault: other commands ignored)
  BOOST_TEST(d.state() == S::kFault);
  BOOST_TEST(d.update(cw::kFaultReset, kCst) == S::kSwitchOnDisabled);
  // Holding bit 7 afterwards neither loops nor blocks: Switch on disabled stays
  // (fault reset is not a transition there) until bit 7 drops and shutdown comes.
  BOOST_TEST(d.update(cw::kFaultReset, kCst) == S::kSwitchOnDisabled);
  BOOST_TEST(d.update(cw::kShutdown, kCst) == S::kReadyToSwitchOn);
}

BOOST_AUTO_TEST_CASE(quick_stop_with_ramp_goes_to_switch_on_disabled) {
  Cia402Drive d(Cia402DriveConfig{1, 1, 5});
  driveTo(d, S::kOperationEnabled);
  BOOST_TEST(d.update(cw::kQuickStop, kCst) == S::kQuickStopActive);  // 11
  for (int i = 0; i < 4; ++i) {
    // Enable operation does not leave the ramp (option codes 1–3).
    BOOST_TEST(d.update(cw::kEnableOperation, kCst) == S::kQuickStopActive);
  }
  BOOST_TEST(d.update(cw::kQuickStop, kCst) == S::kSwitchOnDisabled);  // 12 (auto after 5 ticks)
  // Quick stop from Ready / Switched on is transition 7 / 10.
  driveTo(d, S::kSwitchedOn);
  BOOST_TEST(d.update(cw::kQuickStop, kCst) == S::kSwitchOnDisabled);
}

BOOST_AUTO_TEST_CASE(modes_of_operation_and_display) {
  Cia402Drive d;
  BOOST_TEST(d.modeDisplay() == 0);
  d.update(cw::kDisableVoltage, kCsp);
  BOOST_TEST(d.modeDisplay() == kCsp);
  d.update(cw::kShutdown, kCsv);
  BOOST_TEST(d.modeDisplay() == kCsv);
  d.update(cw::kSwitchOn, 1);  // profile position: not supported → display unchanged
  BOOST_TEST(d.modeDisplay() == kCsv);
  d.update(cw::kEnableOperation, -3);
  BOOST_TEST(d.modeDisplay() == kCsv);
  d.update(cw::kEnableOperation, kCst);
  BOOST_TEST(d.modeDisplay() == kCst);
  BOOST_TEST(d.state() == S::kOperationEnabled);
  BOOST_TEST(isSupportedMode(8));
  BOOST_TEST(isSupportedMode(9));
  BOOST_TEST(isSupportedMode(10));
  BOOST_TEST(!isSupportedMode(0));
  BOOST_TEST(!isSupportedMode(7));
}

BOOST_AUTO_TEST_CASE(config_errors_name_the_field) {
  try {
    Cia402Drive d(Cia402DriveConfig{0, 1, 0});
    BOOST_ERROR("no throw");
  } catch (const std::invalid_argument& e) {
    BOOST_TEST(std::string(e.what()).find("Cia402DriveConfig.init_ticks") != std::string::npos);
  }
  Cia402MasterConfig mc;
  mc.fault_reset_pulse_ticks = 0;
  try {
    Cia402Master m(mc);
    BOOST_ERROR("no throw");
  } catch (const std::invalid_argument& e) {
    BOOST_TEST(std::string(e.what()).find("Cia402MasterConfig.fault_reset_pulse_ticks") != std::string::npos);
  }
}

// ---- master helper -------------------------------------------------------------

namespace {

// Drive + master connected through a bus that delays the controlword and the
// statusword by `latency` cycles each.
struct Loop {
  Cia402Drive drive;
  Cia402Master master;
  std::deque<std::uint16_t> cw_q, sw_q;
  std::int8_t mode_to_drive = kCst;
  int faults_to_inject_on_leave = 0;  // re-raise the fault when the drive leaves Fault (a persistent fault)
  std::uint32_t rising_edges_seen = 0;
  std::uint16_t last_cw_at_drive = 0;

  Loop(int latency, Cia402MasterConfig mc = {}, Cia402DriveConfig dc = {}) : drive(dc), master(mc) {
    for (int i = 0; i < latency; ++i) {
      cw_q.push_back(0);
      sw_q.push_back(0);
    }
  }
  void tick() {
    sw_q.push_back(drive.statusword());
    const std::uint16_t sw = sw_q.front();
    sw_q.pop_front();
    cw_q.push_back(master.update(sw, drive.modeDisplay()));
    const std::uint16_t c = cw_q.front();
    cw_q.pop_front();
    if ((c & cw::kFaultResetBit) && !(last_cw_at_drive & cw::kFaultResetBit)) ++rising_edges_seen;
    last_cw_at_drive = c;
    const S before = drive.state();
    drive.update(c, mode_to_drive);
    if (before == S::kFault && drive.state() != S::kFault && faults_to_inject_on_leave > 0) {
      --faults_to_inject_on_leave;
      drive.raiseFault(0x3210);
    }
  }
  int ticksUntil(S s, int max_ticks) {
    for (int i = 1; i <= max_ticks; ++i) {
      tick();
      if (drive.state() == s && master.state() == s) return i;
    }
    return -1;
  }
};

}  // namespace

BOOST_AUTO_TEST_CASE(master_brings_drive_to_operation_enabled_with_latency) {
  for (int latency : {0, 1, 3}) {
    BOOST_TEST_CONTEXT("latency " << latency) {
      Loop loop(latency);
      const int n = loop.ticksUntil(S::kOperationEnabled, 100);
      BOOST_TEST(n > 0);
      BOOST_TEST(n <= 5 + 8 * latency);
      BOOST_TEST(loop.master.enabled());
      // It stays there, sending enable operation.
      for (int i = 0; i < 20; ++i) loop.tick();
      BOOST_TEST(loop.drive.state() == S::kOperationEnabled);
      BOOST_TEST(loop.master.lastControlword() == cw::kEnableOperation);
      BOOST_TEST(loop.master.faultResetsSent() == 0u);
    }
  }
}

BOOST_AUTO_TEST_CASE(master_recovers_from_fault_with_rising_edges) {
  for (int latency : {0, 1, 3}) {
    BOOST_TEST_CONTEXT("latency " << latency) {
      Loop loop(latency);
      BOOST_REQUIRE(loop.ticksUntil(S::kOperationEnabled, 100) > 0);
      loop.drive.raiseFault(0x2310);
      bool master_saw_fault = false;
      for (int i = 0; i < 20 && !master_saw_fault; ++i) {
        loop.tick();
        master_saw_fault = loop.master.state() == S::kFault;
      }
      BOOST_TEST(master_saw_fault);
      const int n = loop.ticksUntil(S::kOperationEnabled, 200);
      BOOST_TEST(n > 0);
      BOOST_TEST(loop.master.faultResetsSent() >= 1u);
      BOOST_TEST(loop.rising_edges_seen >= 1u);
      BOOST_TEST(loop.drive.errorCode() == 0);
    }
  }
}

BOOST_AUTO_TEST_CASE(master_keeps_pulsing_on_a_persistent_fault) {
  Loop loop(1);
  BOOST_REQUIRE(loop.ticksUntil(S::kOperationEnabled, 100) > 0);
  loop.faults_to_inject_on_leave = 3;  // the first 3 resets "fail": the fault comes back
  loop.drive.raiseFault(0x2310);
  BOOST_TEST(loop.ticksUntil(S::kOperationEnabled, 500) > 0);
  BOOST_TEST(loop.master.faultResetsSent() >= 4u);
  BOOST_TEST(loop.rising_edges_seen >= 4u);
  // Every reset is a separate edge: bit 7 is never high for long.
  BOOST_TEST(loop.master.lastControlword() == cw::kEnableOperation);
}

BOOST_AUTO_TEST_CASE(master_without_auto_reset_stays_in_fault) {
  Cia402MasterConfig mc;
  mc.auto_fault_reset = false;
  Loop loop(1, mc);
  BOOST_REQUIRE(loop.ticksUntil(S::kOperationEnabled, 100) > 0);
  loop.drive.raiseFault(0x2310);
  for (int i = 0; i < 50; ++i) loop.tick();
  BOOST_TEST(loop.drive.state() == S::kFault);
  BOOST_TEST(loop.master.faultResetsSent() == 0u);
  BOOST_TEST(loop.rising_edges_seen == 0u);
}

BOOST_AUTO_TEST_CASE(master_targets_disabled_and_quick_stop) {
  Loop loop(1);
  BOOST_REQUIRE(loop.ticksUntil(S::kOperationEnabled, 100) > 0);
  loop.master.setTarget(Cia402Target::kQuickStop);
  BOOST_TEST(loop.ticksUntil(S::kQuickStopActive, 10) > 0);
  loop.master.setTarget(Cia402Target::kEnabled);  // out of quick stop through Switch on disabled
  BOOST_TEST(loop.ticksUntil(S::kOperationEnabled, 50) > 0);
  loop.master.setTarget(Cia402Target::kDisabled);
  BOOST_TEST(loop.ticksUntil(S::kSwitchOnDisabled, 10) > 0);
  for (int i = 0; i < 10; ++i) loop.tick();
  BOOST_TEST(loop.drive.state() == S::kSwitchOnDisabled);
}

BOOST_AUTO_TEST_CASE(master_waits_for_the_mode_display) {
  Loop loop(1);
  loop.mode_to_drive = 0;  // the application "forgot" 0x6060: display stays 0 ≠ CST
  for (int i = 0; i < 30; ++i) loop.tick();
  BOOST_TEST(loop.drive.state() == S::kSwitchedOn);
  BOOST_TEST(!loop.master.enabled());
  loop.mode_to_drive = kCst;
  BOOST_TEST(loop.ticksUntil(S::kOperationEnabled, 10) > 0);
  BOOST_TEST(loop.master.enabled());
}

BOOST_AUTO_TEST_CASE(no_allocation_in_update) {
  Cia402Drive d;
  Cia402Master m;
  std::uint16_t c = 0;
  const long before = heapAllocations();
  for (int i = 0; i < 10000; ++i) {
    if (i % 997 == 500) d.raiseFault(0x1000);
    c = m.update(d.statusword(), d.modeDisplay());
    d.update(c, kCst);
    (void)decodeStatusword(static_cast<std::uint16_t>(i));
  }
  BOOST_TEST(heapAllocations() == before);
  BOOST_TEST(d.state() == S::kOperationEnabled);
}
