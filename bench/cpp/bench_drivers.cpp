// C++ timing loops for bench/run.py: the two field buses on UDP loopback,
// host and emulated devices in one process.
//   time_can_udp_roundtrip   one MIT command frame out and its reply back
//                            (per motor), and one CanMitBus tick: 12 commands
//                            in one datagram, 12 replies + 6 sensor frames back
//   time_ethercat_udp_cycle  one EthercatBus cycle: the whole process image
//                            (12 CiA 402 drives + IMU + 2 F/T slaves) in one
//                            LRW frame out and back
// lockstep: the device side is stepped in the same thread between send and
// receive (socket + protocol cost, deterministic); threaded: it runs in its
// own thread, blocked in poll(), as the virtual robot would (adds wake-ups).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <thread>

#include "poise/drivers/bus/can_mit_bus.hpp"
#include "poise/emulation/can_robot_emulator.hpp"
#include "poise/drivers/bus/ethercat_bus.hpp"
#include "poise/emulation/ethercat_robot_emulator.hpp"
#include "poise/drivers/can/can_udp_transport.hpp"
#include "poise/emulation/mit_motor_emulator.hpp"

namespace py = pybind11;

namespace poise::bindings {
namespace {

using Clock = std::chrono::steady_clock;
constexpr std::uint32_t kTimeoutUs = 100000;  // never reached on a healthy loopback

bus::CanMitBusConfig canConfig(int motors) {
  bus::CanMitBusConfig c;
  for (int i = 0; i < motors; ++i) {
    bus::CanMotorConfig m;
    m.can_id = static_cast<std::uint8_t>(i + 1);
    c.motors.push_back(m);
  }
  c.read_timeout_us = kTimeoutUs;
  return c;
}

bus::EthercatBusConfig ethercatConfig(int drives) {
  bus::EthercatBusConfig c;
  c.drives.resize(static_cast<std::size_t>(drives));
  c.read_timeout_us = kTimeoutUs;
  return c;
}

ActuatorCommand command(int n, int tick) {
  ActuatorCommand c;
  c.resize(n);
  for (int i = 0; i < n; ++i) {
    c.torque[i] = std::sin(0.01 * tick + i);
    c.kd[i] = 0.5;
  }
  return c;
}

/// Opens two CAN-over-UDP transports wired to each other on 127.0.0.1.
void wire(can::CanUdpTransport& a, can::CanUdpTransport& b) {
  a.open();
  b.open();
  a.setRemote("127.0.0.1", b.localPort());
  b.setRemote("127.0.0.1", a.localPort());
}

can::CanUdpConfig looseConfig() {
  can::CanUdpConfig c;
  c.require_remote = false;
  return c;
}

/// `samples` timed calls of tick(i) [µs] after `warmup` untimed ones; the
/// device thread (if any) runs `device` until the loop ends. GIL released.
py::array_t<double> timeLoop(int samples, const std::function<bool(int)>& tick, const std::function<void()>& device) {
  py::array_t<double> out(samples);
  auto t = out.mutable_unchecked<1>();
  {
    py::gil_scoped_release release;
    std::atomic<bool> stop{false};
    std::thread th;
    if (device) th = std::thread([&] {
      while (!stop.load(std::memory_order_relaxed)) device();
    });
    for (int i = 0; i < 200; ++i) tick(-1);
    for (int i = 0; i < samples; ++i) {
      const auto t0 = Clock::now();
      const bool ok = tick(i);
      t(i) = ok ? std::chrono::duration<double, std::micro>(Clock::now() - t0).count() : NAN;
    }
    stop = true;
    if (th.joinable()) th.join();
  }
  return out;
}

}  // namespace

void expose_bench_drivers(py::module_& bench) {
  bench.def(
      "time_can_udp_roundtrip",
      [](int motors, int samples, bool threaded) {
        if (motors < 1 || motors > bus::kMaxActuators) throw py::value_error("time_can_udp_roundtrip: motors in 1..24");
        if (samples < 1) throw py::value_error("time_can_udp_roundtrip: samples must be >= 1");
        py::dict d;
        {  // one motor: a command frame out, its reply back
          can::CanUdpTransport host(looseConfig()), device(looseConfig());
          wire(host, device);
          can::MitMotorEmulator motor(1, can::MitMotorLimits{});
          can::MitMotorCodec codec(1, can::MitMotorLimits{});
          can::CanFrame cmd, in, reply, back;
          codec.encodeCommand(can::MitCommand{0.1, 0.0, 20.0, 0.5, 1.0}, cmd);
          auto serve = [&] {
            if (!device.waitReadable(1000)) return;
            while (device.receive(in) == can::CanStatus::kOk) {
              if (motor.handle(in, reply) != can::MitEmulatorEvent::kIgnored) device.send(reply);
            }
          };
          auto once = [&](int) {
            host.send(cmd);
            if (!threaded) serve();
            return host.waitReadable(kTimeoutUs) && host.receive(back) == can::CanStatus::kOk;
          };
          d["per_motor"] = timeLoop(samples, once, threaded ? std::function<void()>(serve) : nullptr);
        }
        {  // the whole tick through the bus
          can::CanUdpTransport host(looseConfig()), device(looseConfig());
          wire(host, device);
          const bus::CanMitBusConfig cfg = canConfig(motors);
          bus::CanMitBus b(host, cfg);
          bus::CanRobotEmulator emu(device, cfg);
          b.open();
          emu.poll(kTimeoutUs);
          SensorFrame frame;
          frame.resize(motors);
          b.read(frame);
          const ActuatorCommand c = command(motors, 0);
          auto tick = [&](int) {
            b.write(c);
            if (!threaded) emu.poll(kTimeoutUs);
            return b.read(frame) == bus::BusReadStatus::kOk;
          };
          d["per_tick"] = timeLoop(samples, tick, threaded ? std::function<void()>([&] { emu.poll(1000); }) : nullptr);
          d["frames_per_tick"] = 2 * motors + (cfg.imu ? 2 : 0) + (cfg.foot_ft ? 4 : 0);
        }
        return d;
      },
      py::arg("motors") = 12, py::arg("samples") = 5000, py::arg("threaded") = false,
      "CAN over UDP on 127.0.0.1 [µs]: per_motor = one MIT command frame out and its reply back; per_tick = "
      "one CanMitBus write (all motors, one datagram) + read (every reply and the 6 IMU/F-T frames). NaN marks "
      "a sample whose reply did not arrive.");

  bench.def(
      "time_ethercat_udp_cycle",
      [](int drives, int samples, bool threaded) {
        if (drives < 1 || drives > bus::kMaxActuators) throw py::value_error("time_ethercat_udp_cycle: drives in 1..24");
        if (samples < 1) throw py::value_error("time_ethercat_udp_cycle: samples must be >= 1");
        bus::EthercatBusConfig cfg = ethercatConfig(drives);
        bus::EthercatRobotEmulator emu(cfg);
        emu.open();
        cfg.slave_port = emu.port();
        bus::EthercatBus b(cfg);
        b.open();
        SensorFrame frame;
        frame.resize(drives);
        const ActuatorCommand c = command(drives, 0);
        auto tick = [&](int) {
          b.write(c);
          if (!threaded) emu.poll(kTimeoutUs);
          return b.read(frame) == bus::BusReadStatus::kOk;
        };
        py::dict d;
        d["per_cycle"] = timeLoop(samples, tick, threaded ? std::function<void()>([&] { emu.poll(1000); }) : nullptr);
        d["slaves"] = static_cast<int>(b.master().slaveCount());
        d["image_bytes"] = static_cast<int>(b.master().layout().imageBytes());
        d["all_enabled"] = b.allEnabled();
        return d;
      },
      py::arg("drives") = 12, py::arg("samples") = 5000, py::arg("threaded") = false,
      "EtherCAT over UDP on 127.0.0.1 [µs]: one EthercatBus write + read, the whole process image (drives + IMU "
      "+ 2 F/T slaves) in one LRW frame out and back, drives enabled through CiA 402 during the warm-up. NaN "
      "marks a cycle without a valid reply.");
}

}  // namespace poise::bindings
