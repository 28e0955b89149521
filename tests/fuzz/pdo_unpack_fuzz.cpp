// PDO mapping and unpack: a mapping built from fuzzed entries is either
// rejected at configure time (std::invalid_argument) or unpacks any bytes and
// packs them back identically on every mapped byte; the sensor slaves' TxPDO
// unpacks to finite values or is rejected for reserved status bits.
#include "fuzz_harness.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include "poise/drivers/ethercat/pdo_mapping.hpp"
#include "poise/drivers/ethercat/sensor_pdo.hpp"

using namespace poise::ethercat;

namespace {
// Objects of both directions plus padding; a fuzzed entry picks one and may
// change its length or offset.
const PdoEntry kCandidates[] = {
    {0x6040, 0, 16, -1}, {0x6060, 0, 8, -1},  {0x6071, 0, 16, -1}, {0x607A, 0, 32, -1}, {0x60FF, 0, 32, -1},
    {0x60B2, 0, 16, -1}, {0x2010, 1, 16, -1}, {0x2010, 2, 16, -1}, {0x2011, 0, 32, -1}, {0x6041, 0, 16, -1},
    {0x6061, 0, 8, -1},  {0x6064, 0, 32, -1}, {0x606C, 0, 32, -1}, {0x6077, 0, 16, -1}, {0x603F, 0, 16, -1},
    {0x2012, 0, 32, -1}, {0x0000, 0, 8, -1},  {0x0000, 0, 24, -1}, {0x6099, 0, 16, -1},
};
constexpr std::size_t kCandidateCount = sizeof kCandidates / sizeof kCandidates[0];

std::vector<PdoEntry> entries(const std::uint8_t*& p, const std::uint8_t* end) {
  std::vector<PdoEntry> out;
  if (p >= end) return out;
  const int n = *p++ % 12;
  for (int i = 0; i < n && p + 1 < end; ++i) {
    PdoEntry e = kCandidates[p[0] % kCandidateCount];
    const std::uint8_t tweak = p[1];
    p += 2;
    if (tweak & 0x80) e.bit_offset = static_cast<std::int32_t>(tweak & 0x7F) * ((tweak & 0x40) ? 1 : 8);
    if ((tweak & 0x07) == 0x07) e.bit_length = static_cast<std::uint8_t>(tweak);
    out.push_back(e);
  }
  return out;
}

bool sameMapped(const std::vector<PdoEntry>& list, const std::uint8_t* a, const std::uint8_t* b) {
  std::size_t bit = 0;
  for (const PdoEntry& e : list) {
    const std::size_t start = e.bit_offset >= 0 ? static_cast<std::size_t>(e.bit_offset) : bit;
    bit = start + e.bit_length;
    if (e.index == 0x0000) continue;  // padding is not transmitted content
    for (std::size_t i = start / 8; i < bit / 8; ++i)
      if (a[i] != b[i]) return false;
  }
  return true;
}
}  // namespace

namespace poise::fuzz {
std::size_t maxInputBytes() { return 2 * 25 + 2 * PdoMapping::kMaxPdoBytes; }
std::vector<Bytes> fuzzSeeds() {
  Bytes standard{8, 0, 0, 1, 0, 2, 0, 3, 0, 4, 0, 5, 0, 6, 0, 7, 0,  // rx: the standard 8 entries
                 6, 9, 0, 10, 0, 11, 0, 12, 0, 13, 0, 14, 0};        // tx: the standard 6
  for (int i = 0; i < 40; ++i) standard.push_back(static_cast<std::uint8_t>(i * 7));
  return {standard, Bytes{1, 16, 0, 1, 15, 0}};
}
}  // namespace poise::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::uint8_t* p = data;
  const std::uint8_t* end = data + size;
  const std::vector<PdoEntry> rx = entries(p, end);
  const std::vector<PdoEntry> tx = entries(p, end);
  const std::size_t rest = static_cast<std::size_t>(end - p);
  try {
    const PdoMapping m(rx, tx);
    FUZZ_CHECK(m.rxBytes() <= PdoMapping::kMaxPdoBytes && m.txBytes() <= PdoMapping::kMaxPdoBytes);
    if (rest >= m.rxBytes()) {
      std::vector<std::uint8_t> in(p, p + m.rxBytes()), out(m.rxBytes(), 0);
      RxPdo r;
      m.unpackRx(in.data(), r);
      m.packRx(r, out.data());
      FUZZ_CHECK(sameMapped(rx, in.data(), out.data()));
      const DriveCommand c = DriveScaling{}.fromRx(r, m);
      FUZZ_CHECK(std::isfinite(c.torque) && std::isfinite(c.position) && std::isfinite(c.kp));
    }
    if (rest >= m.txBytes()) {
      std::vector<std::uint8_t> in(p, p + m.txBytes()), out(m.txBytes(), 0);
      TxPdo t;
      m.unpackTx(in.data(), t);
      m.packTx(t, out.data());
      FUZZ_CHECK(sameMapped(tx, in.data(), out.data()));
      const DriveFeedback f = DriveScaling{}.fromTx(t, m);
      FUZZ_CHECK(std::isfinite(f.torque) && std::isfinite(f.position) && std::isfinite(f.velocity));
    }
  } catch (const std::invalid_argument&) {
    // a configuration error, reported at configure time: fine
  }
  if (rest >= kSensorPdoBytes) {
    for (SensorKind k : {SensorKind::kImu, SensorKind::kFootWrench}) {
      SensorPdo s;
      if (unpackSensorPdo(k, p, s)) {
        for (int i = 0; i < 3; ++i) FUZZ_CHECK(std::isfinite(s.a[i]) && std::isfinite(s.b[i]));
        FUZZ_CHECK((s.status & sensor_pdo_status::kReservedMask) == 0);
      } else {
        FUZZ_CHECK((p[0] | (p[1] << 8)) & sensor_pdo_status::kReservedMask);
      }
    }
  }
  return 0;
}
