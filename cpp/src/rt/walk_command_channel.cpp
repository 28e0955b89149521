#include "poise/rt/walk_command_channel.hpp"

#include <array>
#include <cmath>
#include <cstring>
#include <limits>

namespace poise {
namespace rt {

namespace {

constexpr std::uint8_t kMagic[4] = {'P', 'W', 'C', 'M'};

constexpr std::array<std::uint32_t, 256> crcTable() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}
constexpr auto kCrcTable = crcTable();

std::uint16_t get16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
std::uint32_t get32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
void put16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void put32(std::uint8_t* p, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) p[k] = static_cast<std::uint8_t>(v >> (8 * k));
}
float getFloat(const std::uint8_t* p) {
  const std::uint32_t u = get32(p);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}
void putFloat(std::uint8_t* p, double v) {
  const float f = static_cast<float>(v);
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  put32(p, u);
}

}  // namespace

std::uint32_t crc32(const std::uint8_t* data, std::size_t bytes) noexcept {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < bytes; ++i) c = kCrcTable[(c ^ data[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

WalkDatagramStatus decodeWalkDatagram(const std::uint8_t* data, std::size_t capacity, std::size_t bytes,
                                      WalkDatagram& out) noexcept {
  const std::size_t have = bytes < capacity ? bytes : capacity;
  if (have < 6 || std::memcmp(data, kMagic, 4) != 0) return WalkDatagramStatus::kMalformed;
  // the version first: a later version may have another size
  if (get16(data + 4) != kWalkDatagramVersion) return WalkDatagramStatus::kWrongVersion;
  if (bytes > kWalkDatagramBytes) return WalkDatagramStatus::kOversized;
  if (bytes < kWalkDatagramBytes || have < kWalkDatagramBytes) return WalkDatagramStatus::kMalformed;
  if (crc32(data, 28) != get32(data + 28)) return WalkDatagramStatus::kMalformed;
  const std::uint16_t flags = get16(data + 6);
  if ((flags & ~kWalkFlagWalk) != 0 || get32(data + 12) != 0) return WalkDatagramStatus::kMalformed;
  const float f = getFloat(data + 16), l = getFloat(data + 20), w = getFloat(data + 24);
  if (!std::isfinite(f) || !std::isfinite(l) || !std::isfinite(w)) return WalkDatagramStatus::kMalformed;
  out.sequence = get32(data + 8);
  out.walk = (flags & kWalkFlagWalk) != 0;
  out.command = WalkCommand{f, l, w};
  return WalkDatagramStatus::kOk;
}

void encodeWalkDatagram(const WalkDatagram& d, std::uint8_t out[kWalkDatagramBytes]) noexcept {
  std::memcpy(out, kMagic, 4);
  put16(out + 4, kWalkDatagramVersion);
  put16(out + 6, d.walk ? kWalkFlagWalk : 0);
  put32(out + 8, d.sequence);
  put32(out + 12, 0);
  putFloat(out + 16, d.command.forward);
  putFloat(out + 20, d.command.lateral);
  putFloat(out + 24, d.command.yaw_rate);
  put32(out + 28, crc32(out, 28));
}

WalkCommandChannel::WalkCommandChannel(const std::string& address, std::uint16_t port, double timeout)
    : timeout_(timeout), last_accepted_(-std::numeric_limits<double>::infinity()) {
  udp::UdpSocketOptions o;
  o.bind_address = address;
  o.bind_port = port;
  o.owner = "poise_rt command channel";
  o.address_field = "commands.address";
  o.port_field = "commands.port";
  socket_.open(o);
}

bool WalkCommandChannel::poll(double now) noexcept {
  bool accepted = false;
  std::uint8_t buffer[64];
  for (;;) {
    const ssize_t n = socket_.receive(buffer, sizeof buffer, nullptr);
    if (n < 0) break;  // −EAGAIN: nothing more queued
    ++counters_.received;
    WalkDatagram d;
    switch (decodeWalkDatagram(buffer, sizeof buffer, static_cast<std::size_t>(n), d)) {
      case WalkDatagramStatus::kMalformed: ++counters_.malformed; continue;
      case WalkDatagramStatus::kOversized: ++counters_.oversized; continue;
      case WalkDatagramStatus::kWrongVersion: ++counters_.wrong_version; continue;
      case WalkDatagramStatus::kOk: break;
    }
    // a silent channel forgets its sender's sequence: a restarted sender is heard again
    const bool fresh_sender = !have_sequence_ || now - last_accepted_ > timeout_;
    if (!fresh_sender && d.sequence <= latest_.sequence) {
      ++counters_.out_of_order;
      continue;
    }
    latest_ = d;
    have_sequence_ = true;
    last_accepted_ = now;
    ++counters_.accepted;
    accepted = true;
  }
  return accepted;
}

}  // namespace rt
}  // namespace poise
