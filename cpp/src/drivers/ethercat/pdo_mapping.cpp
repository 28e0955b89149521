// PDO mapping — validation at configure time, RT-safe little-endian pack/unpack.
#include "poise/drivers/ethercat/pdo_mapping.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "poise/common/config_error.hpp"
#include "poise/drivers/ethercat/little_endian.hpp"

namespace poise::ethercat {

namespace {

constexpr PdoDirection kRx = PdoDirection::kRx;
constexpr PdoDirection kTx = PdoDirection::kTx;

// Indexed by PdoObject.
constexpr PdoObjectInfo kDictionary[kPdoObjectCount] = {
    {0x6040, 0x00, 16, kRx, "controlword"},
    {0x6060, 0x00, 8, kRx, "modes of operation"},
    {0x6071, 0x00, 16, kRx, "target torque"},
    {0x607A, 0x00, 32, kRx, "target position"},
    {0x60FF, 0x00, 32, kRx, "target velocity"},
    {0x60B2, 0x00, 16, kRx, "torque offset"},
    {0x2010, 0x01, 16, kRx, "position gain kp"},
    {0x2010, 0x02, 16, kRx, "velocity gain kd"},
    {0x2011, 0x00, 32, kRx, "target torque (REAL32)"},
    {0x6041, 0x00, 16, kTx, "statusword"},
    {0x6061, 0x00, 8, kTx, "modes of operation display"},
    {0x6064, 0x00, 32, kTx, "position actual value"},
    {0x606C, 0x00, 32, kTx, "velocity actual value"},
    {0x6077, 0x00, 16, kTx, "torque actual value"},
    {0x603F, 0x00, 16, kTx, "error code"},
    {0x2012, 0x00, 32, kTx, "torque actual (REAL32)"},
};

std::string hex(unsigned v, int digits) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%0*X", digits, v);
  return buf;
}

std::string entryName(PdoDirection dir, std::size_t i, const PdoEntry& e) {
  return std::string("PdoMapping.") + (dir == kRx ? "rx" : "tx") + "[" + std::to_string(i) + "] (" +
         hex(e.index, 4) + ":" + hex(e.subindex, 2).substr(2) + ", " + std::to_string(e.bit_length) + " bits)";
}

std::string validObjects(PdoDirection dir) {
  std::string s;
  for (const PdoObjectInfo& o : kDictionary) {
    if (o.direction != dir) continue;
    if (!s.empty()) s += ", ";
    s += hex(o.index, 4) + ":" + hex(o.subindex, 2).substr(2) + " " + o.name + " (" + std::to_string(o.bits) + " bits)";
  }
  return s + ", or padding 0x0000:00 (multiple of 8 bits)";
}

template <typename To>
To saturate(double x) {
  if (!std::isfinite(x)) return 0;
  const double r = std::nearbyint(x);
  if (r <= static_cast<double>(std::numeric_limits<To>::min())) return std::numeric_limits<To>::min();
  if (r >= static_cast<double>(std::numeric_limits<To>::max())) return std::numeric_limits<To>::max();
  return static_cast<To>(r);
}

float toFloat(double x) {
  if (!std::isfinite(x)) return 0.0f;
  const double m = static_cast<double>(std::numeric_limits<float>::max());
  return static_cast<float>(x > m ? m : (x < -m ? -m : x));
}

}  // namespace

const PdoObjectInfo& objectInfo(PdoObject o) {
  const std::size_t i = static_cast<std::size_t>(o);
  return kDictionary[i < kPdoObjectCount ? i : 0];
}

bool findObject(std::uint16_t index, std::uint8_t subindex, PdoObject& out) {
  for (std::size_t i = 0; i < kPdoObjectCount; ++i) {
    if (kDictionary[i].index == index && kDictionary[i].subindex == subindex) {
      out = static_cast<PdoObject>(i);
      return true;
    }
  }
  return false;
}

std::vector<PdoEntry> PdoMapping::standardRx() {
  return {{0x6040, 0, 16}, {0x6060, 0, 8}, {0x6071, 0, 16}, {0x607A, 0, 32},
          {0x60FF, 0, 32}, {0x60B2, 0, 16}, {0x2010, 1, 16}, {0x2010, 2, 16}};
}

std::vector<PdoEntry> PdoMapping::standardTx() {
  return {{0x6041, 0, 16}, {0x6061, 0, 8}, {0x6064, 0, 32}, {0x606C, 0, 32}, {0x6077, 0, 16}, {0x603F, 0, 16}};
}

PdoMapping::PdoMapping() : PdoMapping(standardRx(), standardTx()) {}

PdoMapping::PdoMapping(const std::vector<PdoEntry>& rx, const std::vector<PdoEntry>& tx)
    : rx_entries_(rx), tx_entries_(tx) {
  offsets_.fill(-1);
  build(rx_entries_, kRx);
  build(tx_entries_, kTx);
}

void PdoMapping::build(const std::vector<PdoEntry>& entries, PdoDirection dir) {
  std::array<std::int16_t, kMaxPdoBytes> owner;  // entry index occupying each byte, −1 = free
  owner.fill(-1);
  std::size_t next_bit = 0, end_byte = 0;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const PdoEntry& e = entries[i];
    const std::string name = entryName(dir, i, e);
    const bool padding = e.index == 0x0000;
    PdoObject obj = PdoObject::kCount;
    if (padding) {
      if (e.subindex != 0 || e.bit_length == 0 || e.bit_length % 8 != 0)
        throw std::invalid_argument(name + ": padding must be 0x0000:00 with a non-zero multiple of 8 bits");
    } else {
      if (!findObject(e.index, e.subindex, obj))
        throw std::invalid_argument(name + ": unknown object; valid " + (dir == kRx ? "RxPDO" : "TxPDO") +
                                    " objects: " + validObjects(dir));
      const PdoObjectInfo& info = objectInfo(obj);
      if (info.direction != dir)
        throw std::invalid_argument(name + ": " + info.name + " is a " + (dir == kRx ? "TxPDO" : "RxPDO") +
                                    " object; valid here: " + validObjects(dir));
      if (e.bit_length != info.bits)
        throw std::invalid_argument(name + ": " + info.name + " has " + std::to_string(info.bits) +
                                    " bits, bit_length must be " + std::to_string(info.bits));
      if (offsets_[static_cast<std::size_t>(obj)] >= 0)
        throw std::invalid_argument(name + ": " + info.name + " is mapped twice");
    }
    std::size_t bit = next_bit;
    if (e.bit_offset >= 0) {
      if (e.bit_offset % 8 != 0)
        throw std::invalid_argument(name + ": bit_offset = " + std::to_string(e.bit_offset) +
                                    ": expected a multiple of 8 (bit-level mapping is not supported)");
      bit = static_cast<std::size_t>(e.bit_offset);
    } else if (e.bit_offset != -1) {
      throw std::invalid_argument(name + ": bit_offset = " + std::to_string(e.bit_offset) +
                                  ": expected -1 (packed) or >= 0");
    }
    const std::size_t first = bit / 8, bytes = e.bit_length / 8u;
    if (first + bytes > kMaxPdoBytes)
      throw std::invalid_argument(name + ": ends at byte " + std::to_string(first + bytes) +
                                  ": the PDO is limited to " + std::to_string(kMaxPdoBytes) + " bytes (oversized)");
    for (std::size_t b = first; b < first + bytes; ++b) {
      if (owner[b] >= 0)
        throw std::invalid_argument(name + ": byte " + std::to_string(b) + " overlaps " +
                                    entryName(dir, static_cast<std::size_t>(owner[b]), entries[owner[b]]));
      owner[b] = static_cast<std::int16_t>(i);
    }
    if (!padding) offsets_[static_cast<std::size_t>(obj)] = static_cast<int>(first);
    next_bit = (first + bytes) * 8;
    if (first + bytes > end_byte) end_byte = first + bytes;
  }
  (dir == kRx ? rx_bytes_ : tx_bytes_) = end_byte;
}

#define POISE_PDO_PUT(obj, fn, value) \
  if (const int o = offsets_[static_cast<std::size_t>(PdoObject::obj)]; o >= 0) le::fn(out + o, value)
#define POISE_PDO_GET(obj, fn, field) \
  if (const int o = offsets_[static_cast<std::size_t>(PdoObject::obj)]; o >= 0) field = le::fn(in + o)

void PdoMapping::packRx(const RxPdo& in, std::uint8_t* out) const {
  POISE_PDO_PUT(kControlword, putU16, in.controlword);
  POISE_PDO_PUT(kModesOfOperation, putI8, in.mode_of_operation);
  POISE_PDO_PUT(kTargetTorque, putI16, in.target_torque);
  POISE_PDO_PUT(kTargetPosition, putI32, in.target_position);
  POISE_PDO_PUT(kTargetVelocity, putI32, in.target_velocity);
  POISE_PDO_PUT(kTorqueOffset, putI16, in.torque_offset);
  POISE_PDO_PUT(kPositionGain, putU16, in.kp);
  POISE_PDO_PUT(kVelocityGain, putU16, in.kd);
  POISE_PDO_PUT(kTargetTorqueReal, putF32, in.target_torque_nm);
}

void PdoMapping::unpackRx(const std::uint8_t* in, RxPdo& out) const {
  POISE_PDO_GET(kControlword, getU16, out.controlword);
  POISE_PDO_GET(kModesOfOperation, getI8, out.mode_of_operation);
  POISE_PDO_GET(kTargetTorque, getI16, out.target_torque);
  POISE_PDO_GET(kTargetPosition, getI32, out.target_position);
  POISE_PDO_GET(kTargetVelocity, getI32, out.target_velocity);
  POISE_PDO_GET(kTorqueOffset, getI16, out.torque_offset);
  POISE_PDO_GET(kPositionGain, getU16, out.kp);
  POISE_PDO_GET(kVelocityGain, getU16, out.kd);
  POISE_PDO_GET(kTargetTorqueReal, getF32, out.target_torque_nm);
}

void PdoMapping::packTx(const TxPdo& in, std::uint8_t* out) const {
  POISE_PDO_PUT(kStatusword, putU16, in.statusword);
  POISE_PDO_PUT(kModesOfOperationDisplay, putI8, in.mode_display);
  POISE_PDO_PUT(kPositionActual, putI32, in.position_actual);
  POISE_PDO_PUT(kVelocityActual, putI32, in.velocity_actual);
  POISE_PDO_PUT(kTorqueActual, putI16, in.torque_actual);
  POISE_PDO_PUT(kErrorCode, putU16, in.error_code);
  POISE_PDO_PUT(kTorqueActualReal, putF32, in.torque_actual_nm);
}

void PdoMapping::unpackTx(const std::uint8_t* in, TxPdo& out) const {
  POISE_PDO_GET(kStatusword, getU16, out.statusword);
  POISE_PDO_GET(kModesOfOperationDisplay, getI8, out.mode_display);
  POISE_PDO_GET(kPositionActual, getI32, out.position_actual);
  POISE_PDO_GET(kVelocityActual, getI32, out.velocity_actual);
  POISE_PDO_GET(kTorqueActual, getI16, out.torque_actual);
  POISE_PDO_GET(kErrorCode, getU16, out.error_code);
  POISE_PDO_GET(kTorqueActualReal, getF32, out.torque_actual_nm);
}

#undef POISE_PDO_PUT
#undef POISE_PDO_GET

// ---- scaling ------------------------------------------------------------------

void DriveScaling::validate(const char* owner) const {
  checkRanges(owner, *this);
}

std::int16_t DriveScaling::torqueToPerMille(double torque_nm) const {
  return saturate<std::int16_t>(torque_nm / rated_torque * 1000.0);
}

RxPdo DriveScaling::toRx(const DriveCommand& c) const {
  RxPdo r;
  r.controlword = c.controlword;
  r.mode_of_operation = c.mode_of_operation;
  r.target_torque = torqueToPerMille(c.torque);
  r.target_position = saturate<std::int32_t>(c.position * counts_per_rad);
  r.target_velocity = saturate<std::int32_t>(c.velocity * velocity_counts_per_rad_s);
  r.torque_offset = torqueToPerMille(c.torque_offset);
  r.kp = saturate<std::uint16_t>(c.kp * kp_scale);
  r.kd = saturate<std::uint16_t>(c.kd * kd_scale);
  r.target_torque_nm = toFloat(c.torque);
  return r;
}

DriveFeedback DriveScaling::fromTx(const TxPdo& t, const PdoMapping& mapping) const {
  DriveFeedback f;
  f.statusword = t.statusword;
  f.mode_display = t.mode_display;
  f.position = t.position_actual / counts_per_rad;
  f.velocity = t.velocity_actual / velocity_counts_per_rad_s;
  f.torque = mapping.mapped(PdoObject::kTorqueActualReal) ? static_cast<double>(t.torque_actual_nm)
                                                          : perMilleToTorque(t.torque_actual);
  if (!std::isfinite(f.torque)) f.torque = 0.0;  // a float on the wire may be NaN
  f.error_code = t.error_code;
  return f;
}

DriveCommand DriveScaling::fromRx(const RxPdo& r, const PdoMapping& mapping) const {
  DriveCommand c;
  c.controlword = r.controlword;
  c.mode_of_operation = r.mode_of_operation;
  c.torque = mapping.mapped(PdoObject::kTargetTorqueReal) ? static_cast<double>(r.target_torque_nm)
                                                          : perMilleToTorque(r.target_torque);
  if (!std::isfinite(c.torque)) c.torque = 0.0;  // a float on the wire may be NaN
  c.position = r.target_position / counts_per_rad;
  c.velocity = r.target_velocity / velocity_counts_per_rad_s;
  c.torque_offset = perMilleToTorque(r.torque_offset);
  c.kp = r.kp / kp_scale;
  c.kd = r.kd / kd_scale;
  return c;
}

TxPdo DriveScaling::toTx(const DriveFeedback& f) const {
  TxPdo t;
  t.statusword = f.statusword;
  t.mode_display = f.mode_display;
  t.position_actual = saturate<std::int32_t>(f.position * counts_per_rad);
  t.velocity_actual = saturate<std::int32_t>(f.velocity * velocity_counts_per_rad_s);
  t.torque_actual = torqueToPerMille(f.torque);
  t.error_code = f.error_code;
  t.torque_actual_nm = toFloat(f.torque);
  return t;
}

}  // namespace poise::ethercat
