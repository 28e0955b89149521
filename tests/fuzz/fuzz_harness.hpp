// Shared by the decoder fuzz harnesses in tests/fuzz: each harness defines
// LLVMFuzzerTestOneInput (libFuzzer's entry point, so clang can build it with
// -fsanitize=fuzzer) and fuzzSeeds() (valid encodings the deterministic
// driver fuzz_main.cpp mutates; gcc has no libFuzzer). A violated property
// prints the harness's message and aborts, so the driver (and ctest) fail.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "poise/drivers/can/can_frame.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace poise::fuzz {

using Bytes = std::vector<std::uint8_t>;

/// Valid (or nearly valid) inputs to start mutations from.
std::vector<Bytes> fuzzSeeds();
/// Longest input the decoder can meaningfully read; the driver also tries
/// every length 0 … maxInputBytes() + 8.
std::size_t maxInputBytes();

/// The input being run (set by the driver), written out when a run fails.
inline const Bytes* g_current_input = nullptr;

/// Prints the current input as hex and writes it to fuzz-failure.bin (to be
/// kept under regressions/<harness>/ once the decoder is fixed).
inline void dumpCurrentInput() {
  if (g_current_input == nullptr) return;
  std::fprintf(stderr, "input (%zu bytes):", g_current_input->size());
  for (std::uint8_t b : *g_current_input) std::fprintf(stderr, " %02x", b);
  std::fprintf(stderr, "\n");
  if (std::FILE* f = std::fopen("fuzz-failure.bin", "wb")) {
    std::fwrite(g_current_input->data(), 1, g_current_input->size(), f);
    std::fclose(f);
  }
}

[[noreturn]] inline void fail(const char* what, const char* file, int line) {
  std::fprintf(stderr, "fuzz property violated: %s (%s:%d)\n", what, file, line);
  dumpCurrentInput();
  std::abort();
}

/// A CanFrame from raw bytes, every field unconstrained (dlc up to 255, ids
/// beyond 29 bits): bytes 0–3 id (big-endian; bit 31 extended, bit 30 RTR,
/// the rest the id), byte 4 dlc, bytes 5–12 data (missing bytes are 0).
inline can::CanFrame frameFromBytes(const std::uint8_t* d, std::size_t n) {
  auto at = [&](std::size_t i) -> std::uint8_t { return i < n ? d[i] : 0; };
  const std::uint32_t raw = (std::uint32_t{at(0)} << 24) | (std::uint32_t{at(1)} << 16) |
                            (std::uint32_t{at(2)} << 8) | at(3);
  can::CanFrame f;
  f.extended = (raw & 0x80000000u) != 0;
  f.rtr = (raw & 0x40000000u) != 0;
  f.id = raw & 0x3FFFFFFFu;
  f.dlc = at(4);
  for (std::size_t i = 0; i < 8; ++i) f.data[i] = at(5 + i);
  return f;
}

/// The inverse of frameFromBytes (for seeds).
inline Bytes bytesFromFrame(const can::CanFrame& f) {
  const std::uint32_t raw = f.id | (f.extended ? 0x80000000u : 0u) | (f.rtr ? 0x40000000u : 0u);
  Bytes b{static_cast<std::uint8_t>(raw >> 24), static_cast<std::uint8_t>(raw >> 16),
          static_cast<std::uint8_t>(raw >> 8), static_cast<std::uint8_t>(raw), f.dlc};
  for (std::uint8_t x : f.data) b.push_back(x);
  return b;
}

}  // namespace poise::fuzz

#define FUZZ_CHECK(cond)                                              \
  do {                                                                \
    if (!(cond)) ::poise::fuzz::fail(#cond, __FILE__, __LINE__);      \
  } while (0)
