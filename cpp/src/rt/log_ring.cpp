#include "poise/rt/log_ring.hpp"

#include "poise/common/config_error.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <stdexcept>

namespace poise {
namespace rt {

LogRing::LogRing(std::vector<std::string> columns, int capacity) {
  if (capacity < 2 || (capacity & (capacity - 1)) != 0)
    throwConfigError("LogRing", "capacity", configValueText(capacity), "a power of two ≥ 2");
  for (const auto& c : columns)
    if (c.empty() || c.find_first_of(",\n") != std::string::npos || c == "seq")
      throw std::invalid_argument("LogRing.columns: invalid column name '" + c + "' (empty, ',' or newline, or 'seq')");
  columns_.reserve(columns.size() + 1);
  columns_.emplace_back("seq");
  for (auto& c : columns) columns_.push_back(std::move(c));
  num_columns_ = static_cast<int>(columns_.size());
  mask_ = static_cast<std::uint64_t>(capacity) - 1;
  slots_.assign(static_cast<std::size_t>(capacity) * static_cast<std::size_t>(num_columns_), 0.0);
}

double* LogRing::reserve() noexcept {
  const std::uint64_t head = head_.load(std::memory_order_relaxed);
  const std::uint64_t tail = tail_.load(std::memory_order_acquire);
  reserved_ = head - tail <= mask_;
  if (!reserved_) return nullptr;
  return &slots_[(head & mask_) * static_cast<std::uint64_t>(num_columns_)];
}

void LogRing::commit() noexcept {
  const std::uint64_t seq = seq_.fetch_add(1, std::memory_order_relaxed);
  if (!reserved_) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  const std::uint64_t head = head_.load(std::memory_order_relaxed);
  slots_[(head & mask_) * static_cast<std::uint64_t>(num_columns_)] = static_cast<double>(seq);
  head_.store(head + 1, std::memory_order_release);
  reserved_ = false;
}

int LogRing::drain(double* out, int max_records) noexcept {
  const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
  const std::uint64_t head = head_.load(std::memory_order_acquire);
  const int n = static_cast<int>(std::min<std::uint64_t>(head - tail, static_cast<std::uint64_t>(max_records)));
  const auto width = static_cast<std::size_t>(num_columns_);
  for (int k = 0; k < n; ++k)
    std::memcpy(out + static_cast<std::size_t>(k) * width, &slots_[((tail + static_cast<std::uint64_t>(k)) & mask_) * width],
                width * sizeof(double));
  tail_.store(tail + static_cast<std::uint64_t>(n), std::memory_order_release);
  return n;
}

LogWriter::LogWriter(LogRing& ring, const std::string& path) : ring_(ring), path_(path) {
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw std::runtime_error("log file " + path + ": cannot open for writing: " + std::strerror(errno));
  std::string header = "POISE_RT_LOG 1 " + std::to_string(ring.numColumns()) + "\n";
  for (std::size_t i = 0; i < ring.columns().size(); ++i) header += (i ? "," : "") + ring.columns()[i];
  header += "\n";
  std::fwrite(header.data(), 1, header.size(), file_);
  buffer_.resize(static_cast<std::size_t>(ring.capacity()) * static_cast<std::size_t>(ring.numColumns()));
  thread_ = std::thread([this] { loop(); });
}

LogWriter::~LogWriter() { finish(); }

void LogWriter::loop() {
  const int max_records = ring_.capacity();
  for (;;) {
    const bool stopping = stop_.load(std::memory_order_acquire);
    const int n = ring_.drain(buffer_.data(), max_records);
    if (n > 0) {
      std::fwrite(buffer_.data(), sizeof(double) * static_cast<std::size_t>(ring_.numColumns()),
                  static_cast<std::size_t>(n), file_);
      written_.fetch_add(static_cast<std::uint64_t>(n));
    }
    if (stopping && n == 0) break;
    if (n < max_records / 4) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

void LogWriter::finish() {
  if (thread_.joinable()) {
    stop_.store(true, std::memory_order_release);
    thread_.join();
  }
  if (file_) {
    std::fclose(file_);
    file_ = nullptr;
  }
}

}  // namespace rt
}  // namespace poise
