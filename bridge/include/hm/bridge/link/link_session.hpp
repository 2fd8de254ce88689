/// @file
/// LinkSession: the bridge's end of the wire protocol, with no clock and no I/O of its own.
///   bytes in -> streaming frame decoder -> Hello handshake (refuses another protocol version or
///   schema hash, by name) -> typed firmware messages handed to a LinkHandler once linked;
///   send() encodes bridge messages (sequence numbers) into a transmit queue the caller flushes;
///   HelloRequest while unlinked, Ping keepalive with round-trip time while linked.
#pragma once
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "hm/proto/codec.hpp"
#include "hm/proto/frame.hpp"
#include "hm/proto/messages.hpp"

namespace hm::link {

/// Receiver of the firmware's messages (only after a matching Hello).
class LinkHandler {
 public:
  virtual ~LinkHandler() = default;
  /// A matching Hello was accepted at now_s (s): a new link, a board reset or the answer to a
  /// HelloRequest.
  virtual void on_hello(const proto::Hello& h, double now_s) = 0;
  virtual void on_telemetry(const proto::Telemetry& t, double now_s) = 0;
  virtual void on_scan(const proto::SonarScan& s) = 0;
  virtual void on_strip(const proto::GridStrip& s) = 0;
  virtual void on_delta(const proto::GridDelta& d) = 0;
  virtual void on_ack(const proto::Ack& a) = 0;
  virtual void on_status_log(const proto::StatusLog& s) = 0;
  virtual void on_sonar_mounts(const proto::SonarMounts& m) = 0;
  /// The board self-test ended (the answer to Mode SelfTest; the mapping bridge ignores it).
  virtual void on_self_test(const proto::SelfTestReport& /*r*/) {}
  /// The Pong to our last Ping (sent at sent_s) arrived at now_s, stamped fw_time_ms by the
  /// firmware.
  virtual void on_pong(uint32_t fw_time_ms, double sent_s, double now_s) = 0;
};

/// Link-level counters (decoder counters include everything since start).
struct SessionCounters {
  uint64_t bytes_rx = 0;
  uint64_t bytes_tx = 0;
  uint64_t decode_errors = 0;   ///< valid frame, payload did not decode
  uint64_t frames_ignored = 0;  ///< frames before a valid handshake, or bridge->firmware types
  uint64_t hellos = 0;
  uint64_t handshake_refusals = 0;
  uint64_t transport_reopens = 0;
  uint64_t pings_sent = 0;
  uint64_t pongs = 0;
  double last_rtt_s = 0.0;  ///< Ping -> Pong round trip
};

/// Timing of the session's own traffic (caller's clock, s).
struct SessionConfig {
  double ping_period_s = 0.25;          ///< keepalive (the firmware stops after 1 s of silence)
  double hello_request_period_s = 2.0;  ///< HelloRequest while no valid Hello was accepted
};

/// One link to one firmware. Not thread-safe.
class LinkSession {
 public:
  /// log: one-line sink for handshake refusals (may be empty).
  LinkSession(const SessionConfig& cfg, std::function<void(const std::string&)> log);

  /// Feeds n bytes received at now_s; decoded messages go to handler (not owned).
  void on_bytes(const uint8_t* data, size_t n, double now_s, LinkHandler& handler);
  /// The transport was (re)opened: partial frames dropped, the link considered down until the
  /// next Hello, a HelloRequest due at now_s.
  void on_transport_reopened(double now_s);

  /// Encodes m into the transmit queue; returns the sequence number it carries.
  template <typename M>
  uint8_t send(const M& m) {
    uint8_t buf[proto::kMaxWireFrameBytes];
    size_t n = 0;
    const uint8_t seq = encoder_.next_seq();
    if (encoder_.encode(m, buf, sizeof(buf), &n) == Status::Ok) tx_.insert(tx_.end(), buf, buf + n);
    return seq;
  }
  /// Queues a HelloRequest when unlinked and one is due.
  void request_hello_if_due(double now_s);
  /// Queues a HelloRequest (linked or not) unless one went out less than a request period ago.
  void request_hello(double now_s);
  /// Queues a Ping when linked and one is due.
  void ping_if_due(double now_s);
  /// Appends the transmit queue to tx_out and empties it.
  void flush(std::vector<uint8_t>& tx_out);

  /// True after a matching Hello (until a mismatching one or a reopen).
  bool linked() const { return linked_; }
  /// Why the last Hello was refused ("" when none was).
  const std::string& handshake_error() const { return handshake_error_; }
  /// The last accepted Hello (zeroes before the first).
  const proto::Hello& hello() const { return hello_; }
  const SessionCounters& counters() const { return counters_; }
  const proto::LinkCounters<uint32_t>& decoder_counters() const { return decoder_.counters(); }

 private:
  void on_frame(const proto::Frame& f, double now_s, LinkHandler& handler);
  void on_hello(const proto::Hello& h, double now_s, LinkHandler& handler);

  SessionConfig cfg_;
  std::function<void(const std::string&)> log_;
  proto::FrameDecoder<proto::kDefaultDecoderBytes, uint32_t> decoder_;
  proto::FrameEncoder encoder_;
  std::vector<uint8_t> tx_;
  SessionCounters counters_;
  bool linked_ = false;
  std::string handshake_error_;
  proto::Hello hello_{};
  double next_hello_request_s_ = 0.0;
  double next_ping_s_ = 0.0;
  uint32_t ping_token_ = 0;
  double ping_sent_s_ = 0.0;
};

/// Text of the refusal for a Hello whose protocol_version / schema_hash do not match this build
/// ("" when they match): "firmware refused: protocol version F differs from the bridge's B" or
/// "firmware refused: schema hash 0xF differs from the bridge's 0xB" (8 hex digits).
std::string handshake_refusal(uint16_t protocol_version, uint32_t schema_hash);

/// "0x%08x".
std::string hex32(uint32_t v);

}  // namespace hm::link
