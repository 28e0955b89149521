// EtherCAT-style process-data exchange over UDP (loopback by default).
//
// Once per tick the master sends ONE frame holding ONE LRW datagram over the
// whole logical process image and receives it back from the slave segment:
//
//   UDP payload = EtherCAT header (length, type 1)
//               + LRW | idx | logical address | len | irq | image[len] | wkc
//   image       = [RxPDO slave 0][RxPDO slave 1]…[RxPDO slave n−1]     outputs, master → slaves
//                 [TxPDO slave 0][TxPDO slave 1]…[TxPDO slave n−1]     inputs,  slaves → master
//
// (outputs block then inputs block, as SOEM's IOmap). Each slave reads its
// RxPDO bytes (+1 to the working counter) and writes its TxPDO bytes (+2), so
// a healthy LRW returns wkc = 3 per slave (1 or 2 for a slave with only
// outputs or only inputs). The frame index (idx) increments every frame; a
// reply with another index is stale.
//
// Lifecycle: construct (validates the layout; std::invalid_argument) → open()
// (sockets; throws naming the field and the errno text) → per tick
// setRx()/setCommand(), send(), receive(deadline), tx()/feedback() — all
// RT-safe: preallocated buffers, no allocation, no exception, non-blocking
// sockets polled with a microsecond deadline → close().
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "poise/drivers/ethercat/ethercat_frame.hpp"
#include "poise/drivers/ethercat/pdo_mapping.hpp"
#include "poise/drivers/udp/udp_socket.hpp"

namespace poise::ethercat {

/// One slave on the bus: its PDO layout and its unit scaling.
struct EthercatSlaveConfig {
  PdoMapping mapping{};
  DriveScaling scaling{};
};

/// Where each slave's PDOs sit in the logical process image. Built once.
class ProcessImageLayout {
 public:
  struct Area {
    std::size_t rx_offset{0}, rx_bytes{0};  ///< byte offset of the RxPDO in the image
    std::size_t tx_offset{0}, tx_bytes{0};  ///< byte offset of the TxPDO in the image
  };

  ProcessImageLayout() = default;
  /// Throws std::invalid_argument ("<owner>.slaves ...") if there is no slave,
  /// a slave maps nothing, or the image exceeds kMaxDatagramDataBytes (naming
  /// the first slave that does not fit).
  ProcessImageLayout(const std::vector<EthercatSlaveConfig>& slaves, std::uint32_t logical_address,
                     const char* owner);

  std::size_t slaveCount() const { return areas_.size(); }
  const Area& area(std::size_t slave) const { return areas_[slave]; }
  std::size_t imageBytes() const { return image_bytes_; }
  std::size_t rxBlockBytes() const { return rx_block_bytes_; }
  std::uint32_t logicalAddress() const { return logical_address_; }
  /// LRW working counter when every slave answers.
  std::uint16_t expectedWkc() const { return expected_wkc_; }
  /// One slave's share of the LRW working counter (1 read + 2 write).
  static std::uint16_t lrwWkc(const Area& a) {
    return static_cast<std::uint16_t>((a.rx_bytes ? 1 : 0) + (a.tx_bytes ? 2 : 0));
  }

 private:
  std::vector<Area> areas_;
  std::size_t image_bytes_{0}, rx_block_bytes_{0};
  std::uint32_t logical_address_{0};
  std::uint16_t expected_wkc_{0};
};

/// Outcome of one master cycle. Never thrown.
enum class BusStatus : std::uint8_t {
  kOk = 0,
  kNoReply,     ///< deadline passed without a reply to the current frame (timeout)
  kWrongWkc,    ///< the reply came back with wkc ≠ expected (a slave missing or not processing)
  kMalformed,   ///< only unparsable / wrongly shaped frames arrived before the deadline
  kStaleIndex,  ///< only replies to older frames arrived before the deadline
  kSendFailed,  ///< sendto() failed (errno in lastErrno())
  kNotOpen,
};
const char* to_string(BusStatus s);

struct EthercatUdpMasterConfig {
  std::string bind_address{"127.0.0.1"};
  std::uint16_t bind_port{0};  ///< 0 = ephemeral
  std::string slave_address{"127.0.0.1"};
  std::uint16_t slave_port{kEthercatUdpPort};
  std::uint32_t logical_address{0x00010000};  ///< start of the process image in the logical space
  std::vector<EthercatSlaveConfig> slaves;    ///< in bus order
};

/// Counters since open(). Per received datagram: replies_ok, wrong_wkc,
/// malformed, stale, foreign (from another address than the slave segment's);
/// per receive() call: no_reply.
struct EthercatUdpMasterCounters {
  std::uint64_t frames_sent{0};
  std::uint64_t replies_ok{0};
  std::uint64_t no_reply{0};
  std::uint64_t wrong_wkc{0};
  std::uint64_t malformed{0};
  std::uint64_t stale{0};
  std::uint64_t foreign{0};
  std::uint64_t send_failed{0};
};

class EthercatUdpMaster {
 public:
  /// Validates the slaves (scalings, image size); throws std::invalid_argument.
  explicit EthercatUdpMaster(EthercatUdpMasterConfig config);
  ~EthercatUdpMaster();
  EthercatUdpMaster(const EthercatUdpMaster&) = delete;
  EthercatUdpMaster& operator=(const EthercatUdpMaster&) = delete;

  /// Creates and binds the socket. Throws std::invalid_argument for an
  /// address that is not IPv4 dotted-quad, std::runtime_error for a socket
  /// error, naming the config field and the errno text. Not RT-safe.
  void open();
  void close();
  bool isOpen() const { return socket_.isOpen(); }
  /// The bound UDP port (the ephemeral one if bind_port = 0); 0 if not open.
  std::uint16_t localPort() const { return socket_.localPort(); }

  const EthercatUdpMasterConfig& config() const { return config_; }
  const ProcessImageLayout& layout() const { return layout_; }
  std::size_t slaveCount() const { return layout_.slaveCount(); }

  /// Packs a slave's RxPDO into the outgoing image (sent by the next send()).
  /// An out-of-range slave index is ignored. RT-safe.
  void setRx(std::size_t slave, const RxPdo& rx);
  /// setRx(slave, scaling.toRx(command)). RT-safe.
  void setCommand(std::size_t slave, const DriveCommand& command);
  /// TxPDO of the last kOk reply (zero before the first one). RT-safe;
  /// an out-of-range index returns a zero TxPdo.
  const TxPdo& tx(std::size_t slave) const;
  /// scaling.fromTx(tx(slave)). RT-safe.
  DriveFeedback feedback(std::size_t slave) const;
  /// The raw TxPDO bytes (layout().area(slave).tx_bytes of them) of the last
  /// kOk reply (zeros before the first); for slaves whose PDO content is not
  /// in the drive dictionary (sensor slaves, sensor_pdo.hpp). nullptr for an
  /// out-of-range index. RT-safe.
  const std::uint8_t* txBytes(std::size_t slave) const;

  /// Sends the frame with the next index. Non-blocking. RT-safe.
  BusStatus send();
  /// Waits up to timeout_us [µs] for the reply to the last sent frame,
  /// discarding (and counting) stale, foreign and malformed datagrams; on kOk
  /// the TxPDOs are unpacked. timeout_us = 0 only drains what is queued. RT-safe.
  BusStatus receive(std::uint32_t timeout_us);
  /// send() then receive(timeout_us). RT-safe.
  BusStatus exchange(std::uint32_t timeout_us);

  /// Broadcast read (BRD) of ESC register 0x0000: the returned working
  /// counter is the number of slaves answering; −1 if no reply within
  /// timeout_us. For activation checks; RT-safe but not meant for the loop.
  int countSlaves(std::uint32_t timeout_us);

  const EthercatUdpMasterCounters& counters() const { return counters_; }
  std::uint8_t lastIndex() const { return idx_; }
  std::uint16_t lastWkc() const { return last_wkc_; }  ///< wkc of the last reply with the current index
  int lastErrno() const { return last_errno_; }

 private:
  enum class Verdict : std::uint8_t { kOk, kWrongWkc, kMalformed, kStale, kForeign };
  Verdict classify(std::size_t bytes, const udp::Endpoint& src);
  BusStatus wait(std::uint32_t timeout_us, bool brd, int* brd_wkc);

  EthercatUdpMasterConfig config_;
  ProcessImageLayout layout_;
  std::vector<TxPdo> tx_;
  TxPdo zero_tx_{};
  std::vector<std::uint8_t> tx_image_;  // inputs block of the last kOk reply
  std::array<std::uint8_t, kMaxFrameBytes> out_{};  // the LRW frame, rebuilt only in open()
  std::array<std::uint8_t, kMaxFrameBytes> in_{};
  std::size_t out_bytes_{0};
  FrameParser parser_;
  EthercatUdpMasterCounters counters_;
  udp::UdpSocket socket_;
  udp::Endpoint slave_{};
  std::uint8_t idx_{0xFF};     // first frame sent has index 0
  bool awaiting_{false};
  std::uint16_t last_wkc_{0};
  int last_errno_{0};
};

// ---- the other side: a segment of emulated slaves (virtual robot) -----------

enum class SegmentStatus : std::uint8_t {
  kOk = 0,         ///< a frame was processed and sent back
  kNoFrame,        ///< nothing arrived before the deadline
  kMalformed,      ///< unparsable frame (length, truncation, datagram count)
  kOversized,      ///< UDP datagram larger than kMaxFrameBytes
  kWrongType,      ///< EtherCAT header type ≠ 1
  kOutOfSequence,  ///< frame index repeats or goes back (within kSequenceWindow)
  kSendFailed,
  kNotOpen,
};
const char* to_string(SegmentStatus s);

struct EthercatUdpSlaveConfig {
  std::string bind_address{"127.0.0.1"};
  std::uint16_t bind_port{kEthercatUdpPort};  ///< 0 = ephemeral (tests)
  std::uint32_t logical_address{0x00010000};
  std::vector<EthercatSlaveConfig> slaves;    ///< must match the master's list
};

struct EthercatUdpSlaveCounters {
  std::uint64_t frames_ok{0};
  std::uint64_t malformed{0};
  std::uint64_t oversized{0};
  std::uint64_t wrong_type{0};
  std::uint64_t out_of_sequence{0};
  std::uint64_t unsupported_datagrams{0};  ///< datagrams passed on untouched (commands not emulated)
  std::uint64_t send_failed{0};
  std::uint64_t rejected() const { return malformed + oversized + wrong_type + out_of_sequence; }
};

/// Optional observer of a segment's raw frames (fault injection by the
/// virtual robot). Called on the thread that polls the segment; an
/// implementation must be RT-safe (no allocation, no exception).
class SegmentFrameHook {
 public:
  virtual ~SegmentFrameHook() = default;
  /// A datagram of `bytes` bytes arrived in `data` (room for `capacity`).
  /// Return false to discard it unprocessed (as if lost on the wire); it may
  /// modify the bytes and `bytes` (≤ capacity) before they are processed.
  virtual bool onReceive(std::uint8_t* data, std::size_t& bytes, std::size_t capacity) noexcept = 0;
  /// The reply is about to be sent back. Return false not to send it; it may
  /// modify the bytes (not their number).
  virtual bool onReply(std::uint8_t* data, std::size_t bytes) noexcept = 0;
};

/// Emulates the ESCs of several slaves behind one UDP socket: for each frame,
/// every present slave whose areas the datagram covers copies its RxPDO out
/// of the image (rx()) and its TxPDO (setTx()) into it, incrementing the
/// working counter (LRW: +1 read, +2 write; LRD/LWR: +1; BRD: +1 per slave;
/// NOP and other commands: untouched), then the frame goes back to its sender.
/// TxPDOs therefore reach the master one frame after setTx(), like a drive
/// latching its inputs. A slave area must lie wholly inside the datagram.
///
/// Deferred reply (the lockstep virtual robot): receive() processes a frame
/// like poll() but keeps it; reply() re-packs every slave's TxPDO from the
/// latest setTx()/setTxBytes() into it and sends it back, so the inputs the
/// master gets are those set in between (the state after a physics step).
/// poll() is receive() then reply().
class EthercatUdpSlaveSegment {
 public:
  /// Frames whose index is within this many steps behind (or equal to) the
  /// last accepted one are out of sequence; a bigger jump is a resync.
  static constexpr int kSequenceWindow = 16;

  /// Throws std::invalid_argument like EthercatUdpMaster.
  explicit EthercatUdpSlaveSegment(EthercatUdpSlaveConfig config);
  ~EthercatUdpSlaveSegment();
  EthercatUdpSlaveSegment(const EthercatUdpSlaveSegment&) = delete;
  EthercatUdpSlaveSegment& operator=(const EthercatUdpSlaveSegment&) = delete;

  /// Throws as EthercatUdpMaster::open(). Not RT-safe.
  void open();
  void close();
  bool isOpen() const { return socket_.isOpen(); }
  std::uint16_t localPort() const { return socket_.localPort(); }

  const ProcessImageLayout& layout() const { return layout_; }
  std::size_t slaveCount() const { return layout_.slaveCount(); }
  const EthercatSlaveConfig& slave(std::size_t i) const { return config_.slaves[i]; }

  /// Processes at most one datagram, waiting up to timeout_us [µs]. RT-safe.
  SegmentStatus poll(std::uint32_t timeout_us);
  /// Deferred reply: takes at most one datagram (waiting up to timeout_us
  /// [µs]), passes it to the hook, processes it and keeps it; kOk means a
  /// reply() is due. A kept, unsent frame is replaced. RT-safe.
  SegmentStatus receive(std::uint32_t timeout_us);
  /// Deferred reply: processes `bytes` bytes of `data` as if they had just
  /// arrived from the sender of the last frame (no hook: a frame the hook
  /// held back, now delivered late) and keeps the result. RT-safe.
  SegmentStatus receiveFrame(const std::uint8_t* data, std::size_t bytes);
  /// Sends the kept frame back after re-packing the TxPDOs (and the hook's
  /// onReply). kNoFrame if none is kept. RT-safe.
  SegmentStatus reply();
  bool replyPending() const { return reply_pending_; }
  /// Sends raw bytes to the sender of the last frame (the hook's delayed or
  /// duplicated replies). False if there was no sender yet or sendto failed. RT-safe.
  bool sendRaw(const std::uint8_t* data, std::size_t bytes);
  /// Installs (or removes, nullptr) the frame hook; it must outlive its use. Not RT-safe.
  void setHook(SegmentFrameHook* hook) { hook_ = hook; }
  /// Same processing on a frame already in memory (no socket; the frame is
  /// modified in place, nothing is sent): kOk means "would be sent back".
  /// RT-safe; for tests and other transports.
  SegmentStatus process(std::uint8_t* frame, std::size_t bytes);

  /// RxPDO last received by a slave (out-of-range: a zero RxPdo). RT-safe.
  const RxPdo& rx(std::size_t slave) const;
  /// Number of frames in which this slave read its RxPDO. RT-safe.
  std::uint64_t rxCount(std::size_t slave) const;
  /// TxPDO written into the next frames. Out-of-range is ignored. RT-safe.
  void setTx(std::size_t slave, const TxPdo& tx);
  /// Raw TxPDO bytes written into the next frames: min(bytes, tx_bytes) of
  /// them; the mapped drive objects of setTx() are packed over them. For
  /// sensor slaves (sensor_pdo.hpp). Out-of-range is ignored. RT-safe.
  void setTxBytes(std::size_t slave, const std::uint8_t* data, std::size_t bytes);
  /// An absent slave does not touch the image or the working counter
  /// (a drive unplugged from the ring). RT-safe.
  void setPresent(std::size_t slave, bool present);
  bool present(std::size_t slave) const;
  /// Forget the last frame index (accept any next index). RT-safe.
  void resetSequence() { has_last_idx_ = false; }

  const EthercatUdpSlaveCounters& counters() const { return counters_; }
  int lastErrno() const { return last_errno_; }

 private:
  EthercatUdpSlaveConfig config_;
  ProcessImageLayout layout_;
  std::vector<RxPdo> rx_;
  std::vector<TxPdo> tx_;
  std::vector<std::uint8_t> tx_raw_;  // per slave, at layout tx offsets − rx block
  std::vector<std::uint8_t> present_;
  std::vector<std::uint64_t> rx_count_;
  RxPdo zero_rx_{};
  std::array<std::uint8_t, kMaxFrameBytes> buf_{};
  FrameParser parser_;
  /// Writes every present slave's TxPDO into the inputs the parsed frame covers.
  void packInputs();

  EthercatUdpSlaveCounters counters_;
  udp::UdpSocket socket_;
  SegmentFrameHook* hook_{nullptr};
  udp::Endpoint sender_{};
  bool has_sender_{false};
  std::size_t reply_bytes_{0};
  bool reply_pending_{false};
  std::uint8_t last_idx_{0};
  bool has_last_idx_{false};
  int last_errno_{0};
};

}  // namespace poise::ethercat
