// Process data objects (PDO) of a CiA 402 servo drive and their mapping into a
// slave's slice of the process image.
//
// RxPDO (master → slave, "outputs") and TxPDO (slave → master, "inputs") are
// lists of object-dictionary entries (index:subindex, bit length), packed in
// list order little-endian, byte aligned (an entry may also give an explicit
// bit offset, which must be a multiple of 8). Padding entries use index 0x0000
// (subindex 0) with any multiple of 8 bits, as in EtherCAT ESI files.
//
// Supported objects (wire types and units):
//
//   RxPDO  0x6040:00 u16  controlword
//          0x6060:00 i8   modes of operation
//          0x6071:00 i16  target torque            [per mille of rated torque]
//          0x607A:00 i32  target position          [counts]
//          0x60FF:00 i32  target velocity          [counts/s]
//          0x60B2:00 i16  torque offset            [per mille of rated torque]
//          0x2010:01 u16  position gain kp         [kp_scale · N·m/rad]     (manufacturer-specific)
//          0x2010:02 u16  velocity gain kd         [kd_scale · N·m·s/rad]   (manufacturer-specific)
//          0x2011:00 f32  target torque            [N·m]                    (float extension)
//   TxPDO  0x6041:00 u16  statusword
//          0x6061:00 i8   modes of operation display
//          0x6064:00 i32  position actual value    [counts]
//          0x606C:00 i32  velocity actual value    [counts/s]
//          0x6077:00 i16  torque actual value      [per mille of rated torque]
//          0x603F:00 u16  error code
//          0x2012:00 f32  torque actual            [N·m]                    (float extension)
//
// Two layers: RxPdo / TxPdo hold the raw wire values (bit-exact), DriveScaling
// converts them to and from SI (DriveCommand / DriveFeedback) per drive.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "poise/common/fields.hpp"

namespace poise::ethercat {

enum class PdoDirection : std::uint8_t { kRx = 0, kTx = 1 };

/// The objects that can be mapped (see the file comment).
enum class PdoObject : std::uint8_t {
  kControlword = 0,
  kModesOfOperation,
  kTargetTorque,
  kTargetPosition,
  kTargetVelocity,
  kTorqueOffset,
  kPositionGain,
  kVelocityGain,
  kTargetTorqueReal,
  kStatusword,
  kModesOfOperationDisplay,
  kPositionActual,
  kVelocityActual,
  kTorqueActual,
  kErrorCode,
  kTorqueActualReal,
  kCount,
};
constexpr std::size_t kPdoObjectCount = static_cast<std::size_t>(PdoObject::kCount);

struct PdoObjectInfo {
  std::uint16_t index;
  std::uint8_t subindex;
  std::uint8_t bits;
  PdoDirection direction;
  const char* name;
};

/// Dictionary entry of an object. RT-safe.
const PdoObjectInfo& objectInfo(PdoObject o);
/// Looks an object up by index:subindex; false if it is not in the dictionary.
bool findObject(std::uint16_t index, std::uint8_t subindex, PdoObject& out);

/// One entry of a PDO mapping list (as in 0x1600 / 0x1A00 entries).
struct PdoEntry {
  std::uint16_t index{0};
  std::uint8_t subindex{0};
  std::uint8_t bit_length{0};
  /// Explicit bit offset in the PDO (multiple of 8), or −1: right after the previous entry.
  std::int32_t bit_offset{-1};
};

/// Raw RxPDO values (wire units). Unmapped fields are not transmitted.
struct RxPdo {
  std::uint16_t controlword{0};
  std::int8_t mode_of_operation{0};
  std::int16_t target_torque{0};    ///< per mille of rated torque
  std::int32_t target_position{0};  ///< counts
  std::int32_t target_velocity{0};  ///< counts/s
  std::int16_t torque_offset{0};    ///< per mille of rated torque
  std::uint16_t kp{0};              ///< kp_scale · N·m/rad
  std::uint16_t kd{0};              ///< kd_scale · N·m·s/rad
  float target_torque_nm{0.0f};     ///< N·m (float extension)
};

/// Raw TxPDO values (wire units).
struct TxPdo {
  std::uint16_t statusword{0};
  std::int8_t mode_display{0};
  std::int32_t position_actual{0};  ///< counts
  std::int32_t velocity_actual{0};  ///< counts/s
  std::int16_t torque_actual{0};    ///< per mille of rated torque
  std::uint16_t error_code{0};
  float torque_actual_nm{0.0f};     ///< N·m (float extension)
};

/// Byte layout of one slave's RxPDO and TxPDO. Built (and validated) once at
/// configure time; pack/unpack are RT-safe (no allocation, no exception) and
/// touch exactly rxBytes() / txBytes() bytes.
class PdoMapping {
 public:
  static constexpr std::size_t kMaxPdoBytes = 128;  ///< per direction

  /// The standard cyclic mapping: Rx = controlword, mode, target torque,
  /// target position, target velocity, torque offset, kp, kd (19 bytes);
  /// Tx = statusword, mode display, position, velocity, torque, error code (15 bytes).
  PdoMapping();

  /// Validates both lists; throws std::invalid_argument naming the entry
  /// ("PdoMapping.rx[2] (0x6099:00, 16 bits): ...") for an unknown object, an
  /// object of the other direction, a bit length that is not the object's, a
  /// duplicate, a non-byte-aligned offset, an overlap or an entry ending past
  /// kMaxPdoBytes.
  PdoMapping(const std::vector<PdoEntry>& rx, const std::vector<PdoEntry>& tx);

  static std::vector<PdoEntry> standardRx();
  static std::vector<PdoEntry> standardTx();

  std::size_t rxBytes() const { return rx_bytes_; }
  std::size_t txBytes() const { return tx_bytes_; }
  /// Byte offset of an object in its PDO, or −1 if it is not mapped. RT-safe.
  int offset(PdoObject o) const { return offsets_[static_cast<std::size_t>(o)]; }
  bool mapped(PdoObject o) const { return offset(o) >= 0; }
  const std::vector<PdoEntry>& rxEntries() const { return rx_entries_; }
  const std::vector<PdoEntry>& txEntries() const { return tx_entries_; }

  /// Writes the mapped RxPDO fields into out[0, rxBytes()). Padding bytes are
  /// left as they are. RT-safe.
  void packRx(const RxPdo& in, std::uint8_t* out) const;
  /// Reads the mapped RxPDO fields from in[0, rxBytes()); unmapped fields of
  /// `out` are left unchanged. RT-safe.
  void unpackRx(const std::uint8_t* in, RxPdo& out) const;
  void packTx(const TxPdo& in, std::uint8_t* out) const;
  void unpackTx(const std::uint8_t* in, TxPdo& out) const;

 private:
  void build(const std::vector<PdoEntry>& entries, PdoDirection dir);

  std::vector<PdoEntry> rx_entries_, tx_entries_;
  std::array<int, kPdoObjectCount> offsets_{};
  std::size_t rx_bytes_{0}, tx_bytes_{0};
};

/// A drive's command in SI units (what the controller computes).
struct DriveCommand {
  std::uint16_t controlword{0};
  std::int8_t mode_of_operation{0};
  double torque{0.0};         ///< N·m
  double position{0.0};       ///< rad
  double velocity{0.0};       ///< rad/s
  double torque_offset{0.0};  ///< N·m (feed-forward in position/velocity modes)
  double kp{0.0};             ///< N·m/rad
  double kd{0.0};             ///< N·m·s/rad
};

/// A drive's feedback in SI units.
struct DriveFeedback {
  std::uint16_t statusword{0};
  std::int8_t mode_display{0};
  double position{0.0};  ///< rad
  double velocity{0.0};  ///< rad/s
  double torque{0.0};    ///< N·m
  std::uint16_t error_code{0};
};

/// Per-drive conversion between wire units and SI, configured per slave.
/// Conversions round to nearest and saturate at the wire type's range; a
/// non-finite input becomes 0 (never NaN to a motor). RT-safe.
struct DriveScaling {
  double counts_per_rad{65536.0 / (2.0 * 3.14159265358979323846)};  ///< position [counts/rad]
  double velocity_counts_per_rad_s{65536.0 / (2.0 * 3.14159265358979323846)};  ///< [(counts/s)/(rad/s)]
  double rated_torque{10.0};  ///< N·m (1000 per mille)
  double kp_scale{10.0};      ///< wire units per N·m/rad (0.1 N·m/rad resolution)
  double kd_scale{100.0};     ///< wire units per N·m·s/rad

  /// Throws std::invalid_argument "<owner>.<field> = <value>: expected …" if a
  /// factor is not finite and > 0.
  void validate(const char* owner) const;

  template <class V>
  static void fields(V& v) {
    using C = DriveScaling;
    v("counts_per_rad", &C::counts_per_rad, field::positive(), "counts/rad", "position encoder scale");
    v("velocity_counts_per_rad_s", &C::velocity_counts_per_rad_s, field::positive(), "(counts/s)/(rad/s)",
      "velocity scale");
    v("rated_torque", &C::rated_torque, field::positive(), "N·m", "the torque of 1000 per mille");
    v("kp_scale", &C::kp_scale, field::positive(), "1/(N·m/rad)", "wire units per N·m/rad of stiffness");
    v("kd_scale", &C::kd_scale, field::positive(), "1/(N·m·s/rad)", "wire units per N·m·s/rad of damping");
  }

  /// SI command → raw RxPDO (fills both the per-mille and the float torque).
  RxPdo toRx(const DriveCommand& c) const;
  /// Raw TxPDO → SI; the torque comes from 0x2012 if `mapping` maps it, else from 0x6077.
  DriveFeedback fromTx(const TxPdo& t, const PdoMapping& mapping) const;
  /// Emulator side: raw RxPDO → SI (torque from 0x2011 if mapped, else 0x6071).
  DriveCommand fromRx(const RxPdo& r, const PdoMapping& mapping) const;
  /// Emulator side: SI feedback → raw TxPDO (both torque representations).
  TxPdo toTx(const DriveFeedback& f) const;

  std::int16_t torqueToPerMille(double torque_nm) const;
  double perMilleToTorque(std::int16_t per_mille) const { return per_mille * rated_torque / 1000.0; }
};

}  // namespace poise::ethercat
