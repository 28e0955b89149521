// Little-endian load/store on byte buffers (EtherCAT is little-endian on the
// wire). Byte-by-byte, so independent of host order and alignment. RT-safe.
#pragma once

#include <cstdint>
#include <cstring>

namespace poise::ethercat::le {

inline void putU8(std::uint8_t* p, std::uint8_t v) { p[0] = v; }
inline void putU16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
inline void putU32(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
  p[2] = static_cast<std::uint8_t>(v >> 16);
  p[3] = static_cast<std::uint8_t>(v >> 24);
}
inline void putI8(std::uint8_t* p, std::int8_t v) { p[0] = static_cast<std::uint8_t>(v); }
inline void putI16(std::uint8_t* p, std::int16_t v) { putU16(p, static_cast<std::uint16_t>(v)); }
inline void putI32(std::uint8_t* p, std::int32_t v) { putU32(p, static_cast<std::uint32_t>(v)); }
inline void putF32(std::uint8_t* p, float v) {
  std::uint32_t u;
  std::memcpy(&u, &v, sizeof u);
  putU32(p, u);
}

inline std::uint8_t getU8(const std::uint8_t* p) { return p[0]; }
inline std::uint16_t getU16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (static_cast<std::uint16_t>(p[1]) << 8));
}
inline std::uint32_t getU32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
inline std::int8_t getI8(const std::uint8_t* p) { return static_cast<std::int8_t>(p[0]); }
inline std::int16_t getI16(const std::uint8_t* p) { return static_cast<std::int16_t>(getU16(p)); }
inline std::int32_t getI32(const std::uint8_t* p) { return static_cast<std::int32_t>(getU32(p)); }
inline float getF32(const std::uint8_t* p) {
  const std::uint32_t u = getU32(p);
  float v;
  std::memcpy(&v, &u, sizeof v);
  return v;
}

}  // namespace poise::ethercat::le
