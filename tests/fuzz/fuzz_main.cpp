// Deterministic fuzz driver for one harness (gcc builds; with clang the
// harness can link -fsanitize=fuzzer instead). From a fixed seed it runs:
//   1. every file in the harness's regression directory and the files/dirs
//      given on the command line (inputs that once broke a decoder),
//   2. every length 0 … maxInputBytes() + 8 filled with 0x00, 0xFF and random bytes,
//   3. each seed, then --runs mutated seeds (bit flips, boundary values,
//      insertions, deletions, truncations, splices),
//   4. --runs / 4 random inputs of random length.
// Each input is an exact-size heap copy, so AddressSanitizer sees any
// over-read. Usage: <harness> [--runs N] [--seed S] [paths...]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <dirent.h>
#include <fstream>
#include <random>
#include <string>
#include <sys/stat.h>

#include "fuzz_harness.hpp"

using poise::fuzz::Bytes;

// ASan / UBSan call this before exiting on a report (weak: absent without sanitizers).
extern "C" void __sanitizer_set_death_callback(void (*callback)(void)) __attribute__((weak));

namespace {

void runOne(const Bytes& in) {
  poise::fuzz::g_current_input = &in;
  // An exact-size copy: reading past the end is a heap-buffer-overflow.
  std::uint8_t* p = in.empty() ? nullptr : new std::uint8_t[in.size()];
  if (p) std::memcpy(p, in.data(), in.size());
  LLVMFuzzerTestOneInput(p, in.size());
  delete[] p;
}

bool readFile(const std::string& path, Bytes& out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  out.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  return true;
}

int runPath(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) return 0;
  if (S_ISDIR(st.st_mode)) {
    int n = 0;
    if (DIR* d = opendir(path.c_str())) {
      while (dirent* e = readdir(d)) {
        if (e->d_name[0] == '.') continue;
        n += runPath(path + "/" + e->d_name);
      }
      closedir(d);
    }
    return n;
  }
  Bytes b;
  if (!readFile(path, b)) return 0;
  std::printf("regression input %s (%zu bytes)\n", path.c_str(), b.size());
  runOne(b);
  return 1;
}

std::uint32_t boundary(std::mt19937& rng) {
  static const std::uint32_t v[] = {0u, 1u, 0x7Fu, 0x80u, 0xFFu, 0x100u, 0x7FFu, 0x800u, 0x7FFFu, 0x8000u,
                                    0xFFFFu, 0x10000u, 0x1FFFFFFFu, 0x7FFFFFFFu, 0x80000000u, 0xFFFFFFFFu};
  return v[rng() % (sizeof v / sizeof v[0])];
}

void mutate(Bytes& b, std::mt19937& rng, std::size_t max_len, const std::vector<Bytes>& seeds) {
  const int n = 1 + static_cast<int>(rng() % 4);
  for (int k = 0; k < n; ++k) {
    const std::size_t pos = b.empty() ? 0 : rng() % b.size();
    switch (rng() % 9) {
      case 0:
        if (!b.empty()) b[pos] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
        break;
      case 1:
        if (!b.empty()) b[pos] = static_cast<std::uint8_t>(rng());
        break;
      case 2:
        if (!b.empty()) b[pos] = static_cast<std::uint8_t>(boundary(rng));
        break;
      case 3:  // a 16- or 32-bit boundary value, either byte order
        if (b.size() >= 4) {
          const std::uint32_t v = boundary(rng);
          const std::size_t at = rng() % (b.size() - 3);
          const bool big = rng() % 2;
          const int width = rng() % 2 ? 2 : 4;
          for (int i = 0; i < width; ++i)
            b[at + i] = static_cast<std::uint8_t>(v >> (8 * (big ? width - 1 - i : i)));
        }
        break;
      case 4:
        if (b.size() < max_len) b.insert(b.begin() + static_cast<long>(pos), static_cast<std::uint8_t>(rng()));
        break;
      case 5:
        if (!b.empty()) b.erase(b.begin() + static_cast<long>(pos));
        break;
      case 6:
        b.resize(b.empty() ? 0 : rng() % (b.size() + 1));
        break;
      case 7: {  // splice the tail of another seed
        const Bytes& o = seeds[rng() % seeds.size()];
        if (!o.empty()) {
          const std::size_t from = rng() % o.size();
          b.resize(std::min(pos, b.size()));
          b.insert(b.end(), o.begin() + static_cast<long>(from), o.end());
        }
        break;
      }
      default:  // duplicate a chunk
        if (!b.empty()) {
          const std::size_t len = 1 + rng() % std::min<std::size_t>(16, b.size() - pos);
          const Bytes chunk(b.begin() + static_cast<long>(pos), b.begin() + static_cast<long>(pos + len));
          b.insert(b.begin() + static_cast<long>(pos), chunk.begin(), chunk.end());
        }
        break;
    }
  }
  if (b.size() > max_len) b.resize(max_len);
}

}  // namespace

int main(int argc, char** argv) {
  long runs = 20000;
  unsigned seed = 1;
  std::vector<std::string> paths;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--runs" && i + 1 < argc) {
      runs = std::stol(argv[++i]);
    } else if (a == "--seed" && i + 1 < argc) {
      seed = static_cast<unsigned>(std::stoul(argv[++i]));
    } else {
      paths.push_back(a);
    }
  }
  if (__sanitizer_set_death_callback != nullptr) __sanitizer_set_death_callback(poise::fuzz::dumpCurrentInput);
  const auto t0 = std::chrono::steady_clock::now();
  long count = 0;
#ifdef POISE_FUZZ_REGRESSIONS
  count += runPath(POISE_FUZZ_REGRESSIONS);
#endif
  for (const std::string& p : paths) count += runPath(p);

  std::mt19937 rng(seed);
  const std::size_t max_len = poise::fuzz::maxInputBytes() + 8;
  for (std::size_t len = 0; len <= max_len; ++len) {
    runOne(Bytes(len, 0x00));
    runOne(Bytes(len, 0xFF));
    Bytes r(len);
    for (int rep = 0; rep < 3; ++rep) {
      for (std::uint8_t& x : r) x = static_cast<std::uint8_t>(rng());
      runOne(r);
    }
    count += 5;
  }
  std::vector<Bytes> seeds = poise::fuzz::fuzzSeeds();
  if (seeds.empty()) seeds.push_back(Bytes{});
  for (const Bytes& s : seeds) runOne(s);
  count += static_cast<long>(seeds.size());
  for (long i = 0; i < runs; ++i) {
    Bytes b = seeds[rng() % seeds.size()];
    mutate(b, rng, max_len, seeds);
    runOne(b);
  }
  count += runs;
  for (long i = 0; i < runs / 4; ++i) {
    Bytes b(rng() % (max_len + 1));
    for (std::uint8_t& x : b) x = static_cast<std::uint8_t>(rng());
    runOne(b);
  }
  count += runs / 4;
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s: %ld inputs (seed %u, lengths 0..%zu) in %.2f s, no property violated\n",
#ifdef POISE_FUZZ_NAME
              POISE_FUZZ_NAME,
#else
              argv[0],
#endif
              count, seed, max_len, s);
  return 0;
}
