// LogRing / LogWriter / LatencyHistogram: nothing logged is lost silently (a
// full ring counts its drops and leaves a seq gap), the file is what
// poise.rt.read_log expects, and the histogram's quantiles are right.
#define BOOST_TEST_MODULE log_ring
#include <boost/test/unit_test.hpp>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include "poise/rt/latency_histogram.hpp"
#include "poise/rt/log_ring.hpp"

using namespace poise::rt;

BOOST_AUTO_TEST_CASE(a_full_ring_drops_and_counts_and_leaves_a_seq_gap) {
  LogRing ring({"a", "b"}, 8);
  BOOST_TEST(ring.numColumns() == 3);
  for (int k = 0; k < 12; ++k) {
    double* r = ring.reserve();
    if (r) r[1] = k, r[2] = 2 * k;
    ring.commit();
  }
  BOOST_TEST(ring.offered() == 12u);
  BOOST_TEST(ring.dropped() == 4u);
  std::vector<double> out(3 * 16);
  BOOST_TEST(ring.drain(out.data(), 16) == 8);
  for (int k = 0; k < 8; ++k) {
    BOOST_TEST(out[3 * k] == k);       // seq
    BOOST_TEST(out[3 * k + 1] == k);   // a
    BOOST_TEST(out[3 * k + 2] == 2 * k);
  }
  // after draining, records flow again and their seq shows the gap 8..11
  double* r = ring.reserve();
  BOOST_REQUIRE(r);
  r[1] = 99;
  ring.commit();
  BOOST_TEST(ring.drain(out.data(), 16) == 1);
  BOOST_TEST(out[0] == 12);
  BOOST_TEST(out[1] == 99);
}

BOOST_AUTO_TEST_CASE(the_writer_thread_drains_everything_to_the_file_format) {
  const std::string path = "log_ring_test.log";
  LogRing ring({"t", "x"}, 64);
  {
    LogWriter writer(ring, path);
    for (int k = 0; k < 5000; ++k) {
      double* r = ring.reserve();
      while (!r) {  // full: count a drop (as the RT loop would) and retry this record
        ring.commit();
        std::this_thread::yield();
        r = ring.reserve();
      }
      r[1] = 0.001 * k;
      r[2] = k * k;
      ring.commit();
    }
    writer.finish();
    BOOST_TEST(writer.written() == 5000u);  // every record that was not dropped
  }
  std::ifstream in(path, std::ios::binary);
  std::string magic, names;
  std::getline(in, magic);
  std::getline(in, names);
  BOOST_TEST(magic == "POISE_RT_LOG 1 3");
  BOOST_TEST(names == "seq,t,x");
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
  const std::size_t n = bytes.size() / (3 * sizeof(double));
  BOOST_TEST(n + ring.dropped() == ring.offered());
  const auto* d = reinterpret_cast<const double*>(bytes.data());
  double last_seq = -1;
  for (std::size_t i = 0; i < n; ++i) {
    BOOST_TEST(d[3 * i] > last_seq);  // strictly increasing; gaps are the drops
    last_seq = d[3 * i];
  }
  std::remove(path.c_str());
}

BOOST_AUTO_TEST_CASE(the_writer_names_an_unwritable_path) {
  LogRing ring({"t"}, 16);
  try {
    LogWriter w(ring, "/nonexistent-dir/x.log");
    BOOST_FAIL("expected std::runtime_error");
  } catch (const std::runtime_error& e) {
    BOOST_TEST(std::string(e.what()).find("/nonexistent-dir/x.log") != std::string::npos);
  }
  BOOST_CHECK_THROW(LogRing({"t"}, 12), std::invalid_argument);
  BOOST_CHECK_THROW(LogRing({"a,b"}, 16), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(histogram_quantiles) {
  LatencyHistogram h(1000, 100'000);  // 1 µs bins up to 100 µs
  for (int k = 1; k <= 100; ++k) h.add(k * 1000 - 500);  // 0.5, 1.5, ..., 99.5 µs
  BOOST_TEST(h.count() == 100u);
  BOOST_TEST(h.quantileNs(0.5) == 50'000.0);   // 50th sample 49.5 µs → bin upper edge 50 µs
  BOOST_TEST(h.quantileNs(0.99) == 99'000.0);
  BOOST_TEST(h.quantileNs(1.0) == 99'500.0);   // the exact max
  BOOST_TEST(h.maxNs() == 99'500);
  h.add(5'000'000);                            // overflow keeps the exact max
  BOOST_TEST(h.overflow() == 1u);
  BOOST_TEST(h.quantileNs(1.0) == 5'000'000.0);
  h.clear();
  BOOST_TEST(h.quantileNs(0.5) == 0.0);
  BOOST_CHECK_THROW(LatencyHistogram(0, 10), std::invalid_argument);
}
