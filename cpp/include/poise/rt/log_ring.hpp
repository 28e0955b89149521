// LogRing — the real-time thread's log: a single-producer / single-consumer
// lock-free ring of fixed-width records (doubles), and LogWriter, the non-RT
// thread that drains it to a file.
//
// Nothing is lost silently: every record offered by the RT thread gets the
// next sequence number (column 0, "seq") whether or not it fits; a full ring
// drops the record and counts it, so the file's seq column has a gap exactly
// where records were dropped and dropped() gives their number.
//
// File format (read by poise.rt.read_log): two text lines
//   POISE_RT_LOG 1 <num_columns>\n
//   <name_0>,<name_1>,...\n
// then records of num_columns little-endian float64, one per tick.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

namespace poise {
namespace rt {

class LogRing {
 public:
  /// `columns` names the record's fields; "seq" is prepended as column 0.
  /// capacity: slots, a power of two ≥ 2. Throws std::invalid_argument. Not RT-safe.
  LogRing(std::vector<std::string> columns, int capacity);

  int numColumns() const noexcept { return num_columns_; }  ///< including seq
  const std::vector<std::string>& columns() const noexcept { return columns_; }
  int capacity() const noexcept { return static_cast<int>(mask_ + 1); }

  /// Producer (RT thread): the slot to fill for the next record, or nullptr if
  /// the ring is full (the record is then dropped and counted by commit()).
  /// Write numColumns() − 1 values at [1..]; column 0 is set by commit(). RT-safe.
  double* reserve() noexcept;
  /// Producer: publishes the reserved slot (or counts a drop if reserve()
  /// returned nullptr). Every call consumes one sequence number. RT-safe.
  void commit() noexcept;

  /// Consumer (writer thread): copies up to max_records records into `out`
  /// (numColumns() doubles each) and returns how many. Lock-free.
  int drain(double* out, int max_records) noexcept;

  std::uint64_t offered() const noexcept { return seq_.load(std::memory_order_relaxed); }
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  std::vector<std::string> columns_;
  int num_columns_;
  std::uint64_t mask_;
  std::vector<double> slots_;
  alignas(64) std::atomic<std::uint64_t> head_{0};  // next slot to write (producer)
  alignas(64) std::atomic<std::uint64_t> tail_{0};  // next slot to read (consumer)
  alignas(64) std::atomic<std::uint64_t> seq_{0};
  std::atomic<std::uint64_t> dropped_{0};
  bool reserved_{false};
};

/// Drains a LogRing to a file from its own (non-RT) thread.
class LogWriter {
 public:
  /// Opens `path` and writes the header; throws std::runtime_error naming the
  /// path. Starts the thread. Not RT-safe.
  LogWriter(LogRing& ring, const std::string& path);
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  /// Drains what is left, closes the file and joins the thread. Idempotent.
  void finish();
  std::uint64_t written() const noexcept { return written_.load(); }
  const std::string& path() const noexcept { return path_; }

 private:
  void loop();

  LogRing& ring_;
  std::string path_;
  std::FILE* file_{nullptr};
  std::vector<double> buffer_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> written_{0};
  std::thread thread_;
};

}  // namespace rt
}  // namespace poise
