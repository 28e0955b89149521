// CanMitBus — ActuatorBus over any can::CanTransport (CAN over UDP, SocketCAN)
// with MIT-mode motors (mit_protocol.hpp) and the IMU / foot F/T sensors as
// their own frames (sensor_frames.hpp).
//
// Per tick: write() encodes one MIT command per motor (actuator → motor space
// through its ActuatorChannel, safety contract of actuator_bus.hpp) and sends
// them as one batch (one datagram over UDP); each motor answers with a reply,
// and the sensor node sends its six frames. read() collects replies and sensor
// frames until every configured device has answered or read_timeout_us has
// passed. Replies are matched by their byte 0 (motor id), not by CAN id
// (firmware-specific). A motor without a reply this tick keeps its last
// values and is counted (actuator_missing, lastMissing()).
//
// Sensor frames: per stream, the sequence byte must advance — d = seq − last
// (mod 256): d = 0 or d ≥ 128 is stale (dropped, counted), d > 1 counts d − 1
// lost samples; after 8 stale frames in a row the stream re-synchronises
// (a restarted sensor). INVALID samples keep the last value and set the
// sensor's fault bit, as FAULT does.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "poise/drivers/bus/actuator_bus.hpp"
#include "poise/drivers/can/can_transport.hpp"
#include "poise/drivers/can/mit_protocol.hpp"
#include "poise/drivers/can/sensor_frames.hpp"

namespace poise {
namespace bus {

/// One motor of the motor map (actuator order).
struct CanMotorConfig {
  std::uint8_t can_id{1};             ///< command CAN id = reply byte 0, 1..255, unique
  can::MitMotorLimits limits{};       ///< the motor's MIT fixed-point ranges
  ActuatorChannel channel{};          ///< direction, zero offset, torque limit, damping

  template <class V>
  static void fields(V& v) {
    using C = CanMotorConfig;
    v("can_id", &C::can_id, field::in(1, 255, "1..255 (0 is the host id)"), "",
      "command CAN id = reply byte 0; unique, outside the sensor ids");
    v("limits", &C::limits, field::any(), "", "the motor's MIT fixed-point ranges");
    v("channel", &C::channel, field::any(), "", "direction, zero offset, torque limit, damping");
  }
};

struct CanMitBusConfig {
  std::vector<CanMotorConfig> motors;            ///< 1..kMaxActuators, actuator order
  bool imu{true};                                 ///< expect the IMU streams (gyro, accel)
  bool foot_ft{true};                             ///< expect the four F/T streams
  std::uint32_t sensor_base_id{can::kDefaultSensorBaseId};  ///< ids base..base+5, ≤ 0x7FF
  std::uint32_t read_timeout_us{500};             ///< read() waits at most this long [µs]
  bool enter_motor_mode_on_open{true};            ///< open() sends "enter motor mode" to every motor

  /// Throws std::invalid_argument naming the field ("CanMitBusConfig.motors[3].can_id
  /// = 7: expected ...") for an empty or too long map, a duplicate or zero id, a
  /// sensor id range colliding with a motor id or above 0x7FF, bad
  /// limits/channel, or a timeout above 1 s. Not RT-safe.
  void validate() const;

  template <class V>
  static void fields(V& v) {
    using C = CanMitBusConfig;
    v("motors", &C::motors, field::any(), "", "one per actuator, in actuator (bus) order");
    v("imu", &C::imu, field::any(), "", "expect the IMU streams (gyro, accel)");
    v("foot_ft", &C::foot_ft, field::any(), "", "expect the four F/T streams (left, right: force, torque)");
    v("sensor_base_id", &C::sensor_base_id, field::in(0, 0x7FA, "≤ 0x7FA (ids base..base+5 are 11-bit)"), "",
      "the sensor streams' CAN ids are base..base+5");
    v("read_timeout_us", &C::read_timeout_us, field::in(0, 1000000, "≤ 1000000 µs"), "µs", "read() waits at most this long");
    v("enter_motor_mode_on_open", &C::enter_motor_mode_on_open, field::any(), "",
      "open() sends \"enter motor mode\" to every motor");
  }
};

class CanMitBus final : public ActuatorBus {
 public:
  /// Validates `config`; keeps a reference to `transport` (which must outlive
  /// the bus; the caller opens it). Not RT-safe.
  CanMitBus(can::CanTransport& transport, CanMitBusConfig config);
  ~CanMitBus() override;

  /// Requires an open transport (std::runtime_error otherwise); resets the
  /// counters; sends "enter motor mode" to every motor if configured.
  void open() override;
  BusReadStatus read(SensorFrame& frame) noexcept override;
  BusWriteStatus write(const ActuatorCommand& command) noexcept override;
  /// Sends damping then "exit motor mode" to every motor. Does not close the transport.
  void close() noexcept override;
  bool isOpen() const noexcept override { return open_; }
  int numActuators() const noexcept override { return static_cast<int>(codecs_.size()); }
  const char* name() const noexcept override { return "can_mit"; }

  const CanMitBusConfig& config() const noexcept { return config_; }
  /// Last measured torque of actuator i [N·m], actuator space (0 if none). RT-safe.
  double measuredTorque(int i) const noexcept;
  /// Last MIT error byte of actuator i. RT-safe.
  std::uint8_t motorErrorCode(int i) const noexcept;

 private:
  struct StreamState {
    bool synced{false};
    std::uint8_t last{0};
    int stale_run{0};
  };
  void dispatch(const can::CanFrame& f, SensorFrame& frame) noexcept;
  void onReply(int motor, const can::CanFrame& f, SensorFrame& frame) noexcept;
  void onSensor(can::SensorStream s, const can::SensorVector& v, SensorFrame& frame) noexcept;
  bool acceptSequence(StreamState& st, std::uint8_t seq) noexcept;
  void sendSpecialToAll(bool enter) noexcept;

  can::CanTransport& transport_;
  CanMitBusConfig config_;
  std::vector<can::MitMotorCodec> codecs_;
  std::vector<can::CanFrame> tx_frames_;
  std::vector<double> torque_;
  std::vector<std::uint8_t> error_code_;
  std::array<std::int16_t, 256> motor_of_id_{};  // byte 0 → actuator index, −1 = none
  std::array<StreamState, can::kSensorStreamCount> streams_{};
  std::uint32_t expected_motors_{0};
  std::uint32_t expected_streams_{0};
  std::uint32_t got_motors_{0};
  std::uint32_t got_streams_{0};
  std::uint32_t fault_bits_{0};
  std::uint64_t sequence_{0};
  std::int64_t t0_ns_{0};
  bool open_{false};
};

}  // namespace bus
}  // namespace poise
