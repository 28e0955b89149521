// Link faults: the seeded decisions (reproducible, at the configured rates,
// one fault per unit), the delay line (FIFO, due ticks, capacity), the
// validation messages, and FaultyCanTransport between two CAN-over-UDP ends
// (loss, DLC corruption, duplication and delay toward the robot; a corrupted
// datagram toward the controller is rejected and counted by its transport).
#define BOOST_TEST_MODULE link_faults
#include <boost/test/unit_test.hpp>

#include <stdexcept>
#include <string>
#include <vector>

#include "poise/drivers/can/can_udp_transport.hpp"
#include "poise/emulation/faulty_can_transport.hpp"
#include "poise/emulation/link_faults.hpp"

using namespace poise;
using namespace poise::faults;

namespace {

std::vector<LinkAction> decisions(const LinkFaultRates& r, std::uint64_t seed, int n) {
  LinkFaultInjector inj(r, seed, "test");
  std::vector<LinkAction> out;
  for (int i = 0; i < n; ++i) out.push_back(inj.next());
  return out;
}

can::CanUdpConfig looseConfig() {
  can::CanUdpConfig c;
  c.require_remote = false;
  return c;
}

can::CanFrame frame(std::uint32_t id, std::uint8_t fill) {
  const std::uint8_t bytes[8] = {fill, fill, fill, fill, fill, fill, fill, fill};
  return can::CanFrame::standard(id, bytes, 8);
}

}  // namespace

BOOST_AUTO_TEST_CASE(decisions_are_seeded_and_at_the_configured_rates) {
  LinkFaultRates r;
  r.loss = 0.10;
  r.corrupt = 0.05;
  r.duplicate = 0.02;
  r.delay = 0.03;
  const auto a = decisions(r, 42, 20000), b = decisions(r, 42, 20000), c = decisions(r, 43, 20000);
  BOOST_TEST((a == b));
  BOOST_TEST((a != c));
  LinkFaultInjector inj(r, 42, "test");
  for (int i = 0; i < 20000; ++i) inj.next();
  const LinkFaultCounters& k = inj.counters();
  BOOST_TEST(k.units == 20000u);
  BOOST_TEST(k.dropped > 1800u);
  BOOST_TEST(k.dropped < 2200u);
  BOOST_TEST(k.corrupted > 850u);
  BOOST_TEST(k.corrupted < 1150u);
  BOOST_TEST(k.duplicated > 300u);
  BOOST_TEST(k.duplicated < 500u);
  BOOST_TEST(k.delayed > 480u);
  BOOST_TEST(k.delayed < 720u);
  BOOST_TEST(k.injected() == k.dropped + k.corrupted + k.duplicated + k.delayed);
  // A clean link never draws and never injects.
  const auto clean = decisions(LinkFaultRates{}, 1, 1000);
  for (LinkAction x : clean) BOOST_TEST((x == LinkAction::kPass));
}

BOOST_AUTO_TEST_CASE(delay_line_is_fifo_by_due_tick_and_bounded) {
  DelayLine d(2, 4);
  const std::uint8_t a[3] = {1, 2, 3}, b[4] = {4, 5, 6, 7}, big[5] = {};
  BOOST_TEST(d.push(a, 3, 5));
  BOOST_TEST(d.push(b, 4, 6));
  BOOST_TEST(!d.push(a, 3, 7));    // full
  std::uint8_t out[4] = {};
  std::size_t n = 0;
  BOOST_TEST(!d.popDue(4, out, n));  // not yet due
  BOOST_TEST(d.popDue(5, out, n));
  BOOST_TEST(n == 3u);
  BOOST_TEST(out[2] == 3);
  BOOST_TEST(!d.push(big, 5, 9));  // too big
  BOOST_TEST(d.popDue(9, out, n));
  BOOST_TEST(out[3] == 7);
  BOOST_TEST(d.size() == 0u);
}

BOOST_AUTO_TEST_CASE(bad_rates_name_the_field) {
  LinkFaultRates r;
  r.loss = -0.1;
  BOOST_CHECK_EXCEPTION(r.validate("FaultOptions.to_robot"), std::invalid_argument, [](const std::invalid_argument& e) {
    return std::string(e.what()).find("FaultOptions.to_robot.loss = -0.1: expected") != std::string::npos;
  });
  r.loss = 0.6;
  r.delay = 0.6;
  BOOST_CHECK_EXCEPTION(r.validate("x"), std::invalid_argument, [](const std::invalid_argument& e) {
    return std::string(e.what()).find("expected ≤ 1") != std::string::npos;
  });
  r.delay = 0.0;
  r.delay_ticks = LinkFaultRates::kMaxDelayTicks + 1;
  BOOST_CHECK_THROW(r.validate("x"), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(faulty_can_transport_between_two_udp_ends) {
  can::CanUdpTransport controller(looseConfig()), robot(looseConfig());
  controller.open();
  robot.open();
  controller.setRemote("127.0.0.1", robot.localPort());
  robot.setRemote("127.0.0.1", controller.localPort());
  LinkFaultRates to_robot, to_controller;
  to_robot.corrupt = 1.0;  // every frame toward the robot: DLC one short
  to_controller.corrupt = 1.0;
  FaultyCanTransport link(robot, to_robot, to_controller, 1);
  BOOST_TEST(!link.active());  // off until the robot's first step
  link.setActive(true);
  link.openCorruptionSocket("127.0.0.1", "127.0.0.1", controller.localPort());

  BOOST_TEST((controller.send(frame(0x01, 0xAB)) == can::CanStatus::kOk));
  BOOST_TEST(link.waitReadable(20000));
  can::CanFrame got;
  BOOST_TEST((link.receive(got) == can::CanStatus::kOk));
  BOOST_TEST(got.dlc == 7);
  BOOST_TEST(got.data[0] == 0xAB);
  BOOST_TEST(link.toRobot().corrupted == 1u);

  // Three batches of two frames: each frame is corrupted on its own (CAN loses
  // and garbles frames one by one), the defects in turn — wrong version,
  // truncated, trailing byte — so six malformed datagrams, each defect twice.
  const can::CanFrame batch[2] = {frame(0x02, 1), frame(0x03, 2)};
  for (int i = 0; i < 3; ++i) BOOST_TEST((link.sendBatch(batch, 2) == can::CanStatus::kOk));
  // One receive() may drop several queued malformed datagrams: drain until all six are seen.
  for (int i = 0; i < 100 && controller.counters().rx_malformed < 6; ++i) {
    if (controller.waitReadable(20000)) BOOST_TEST((controller.receive(got) == can::CanStatus::kMalformed));
  }
  BOOST_TEST(controller.counters().received == 0u);
  BOOST_TEST(controller.counters().rx_malformed == 6u);
  BOOST_TEST(link.toController().corrupted == 6u);
  BOOST_TEST(controller.udpCounters().wrong_version == 2u);
  BOOST_TEST(controller.udpCounters().truncated == 2u);
  BOOST_TEST(controller.udpCounters().trailing_bytes == 2u);
  BOOST_TEST(link.corruptSendFailed() == 0u);
}

BOOST_AUTO_TEST_CASE(duplicate_and_delay_toward_the_robot) {
  can::CanUdpTransport controller(looseConfig()), robot(looseConfig());
  controller.open();
  robot.open();
  controller.setRemote("127.0.0.1", robot.localPort());
  LinkFaultRates dup;
  dup.duplicate = 1.0;
  {
    FaultyCanTransport link(robot, dup, LinkFaultRates{}, 1);
    link.setActive(true);
    controller.send(frame(0x05, 1));
    BOOST_TEST(link.waitReadable(20000));
    can::CanFrame a, b;
    BOOST_TEST((link.receive(a) == can::CanStatus::kOk));
    BOOST_TEST((link.receive(b) == can::CanStatus::kOk));
    BOOST_TEST((a == b));
    BOOST_TEST(link.toRobot().duplicated == 1u);
  }
  LinkFaultRates late;
  late.delay = 1.0;
  late.delay_ticks = 2;
  FaultyCanTransport link(robot, late, LinkFaultRates{}, 1);
  link.setActive(true);
  controller.send(frame(0x06, 9));
  BOOST_TEST(robot.waitReadable(20000));
  can::CanFrame got;
  BOOST_TEST((link.receive(got) == can::CanStatus::kWouldBlock));  // held
  link.tick();
  BOOST_TEST(!link.waitReadable(0));
  link.tick();
  BOOST_TEST(link.waitReadable(0));  // due now
  BOOST_TEST((link.receive(got) == can::CanStatus::kOk));
  BOOST_TEST(got.id == 0x06u);
  BOOST_TEST(link.toRobot().delayed == 1u);
}
