/// @file
/// Framing, handshake, keepalive and the transmit queue (link_session.hpp).
#include "hm/bridge/link/link_session.hpp"

#include <cstdio>
#include <utility>

namespace hm::link {

std::string hex32(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "0x%08x", v);
  return buf;
}

std::string handshake_refusal(uint16_t protocol_version, uint32_t schema_hash) {
  switch (proto::check_peer(protocol_version, schema_hash)) {
    case proto::PeerCheck::ProtocolVersion:
      return "firmware refused: protocol version " + std::to_string(protocol_version) +
             " differs from the bridge's " + std::to_string(proto::kProtocolVersion);
    case proto::PeerCheck::SchemaHash:
      return "firmware refused: schema hash " + hex32(schema_hash) + " differs from the bridge's " +
             hex32(proto::kSchemaHash);
    case proto::PeerCheck::Ok:
      break;
  }
  return "";
}

LinkSession::LinkSession(const SessionConfig& cfg, std::function<void(const std::string&)> log)
    : cfg_(cfg), log_(std::move(log)) {}

void LinkSession::on_bytes(const uint8_t* data, size_t n, double now_s, LinkHandler& handler) {
  counters_.bytes_rx += n;
  for (size_t i = 0; i < n; ++i) {
    proto::Frame f;
    if (decoder_.push(data[i], &f) == Status::Ok) on_frame(f, now_s, handler);
  }
}

void LinkSession::on_transport_reopened(double now_s) {
  decoder_.reset();
  ++counters_.transport_reopens;
  if (log_) log_("link: port reopened, requesting Hello (map and pose kept)");
  linked_ = false;
  next_hello_request_s_ = now_s;
}

namespace {

/// Decodes f as M and hands it on; false when the payload does not decode.
template <typename M, typename F>
bool deliver(const proto::Frame& f, F&& to_handler) {
  M m;
  if (proto::decode_message(f, &m) != Status::Ok) return false;
  to_handler(m);
  return true;
}

}  // namespace

void LinkSession::on_frame(const proto::Frame& f, double now_s, LinkHandler& handler) {
  if (f.type == proto::MsgType::Hello) {
    proto::Hello h;
    if (proto::decode_message(f, &h) != Status::Ok) {
      ++counters_.decode_errors;
      return;
    }
    on_hello(h, now_s, handler);
    return;
  }
  if (!linked_) {
    ++counters_.frames_ignored;
    return;
  }
  bool ok = true;
  switch (f.type) {
    case proto::MsgType::Telemetry:
      ok = deliver<proto::Telemetry>(
          f, [&](const proto::Telemetry& t) { handler.on_telemetry(t, now_s); });
      break;
    case proto::MsgType::SonarScan:
      ok = deliver<proto::SonarScan>(f, [&](const proto::SonarScan& s) { handler.on_scan(s); });
      break;
    case proto::MsgType::GridStrip:
      ok = deliver<proto::GridStrip>(f, [&](const proto::GridStrip& s) { handler.on_strip(s); });
      break;
    case proto::MsgType::GridDelta:
      ok = deliver<proto::GridDelta>(f, [&](const proto::GridDelta& d) { handler.on_delta(d); });
      break;
    case proto::MsgType::Ack:
      ok = deliver<proto::Ack>(f, [&](const proto::Ack& a) { handler.on_ack(a); });
      break;
    case proto::MsgType::Pong:
      ok = deliver<proto::Pong>(f, [&](const proto::Pong& p) {
        if (p.token != ping_token_) return;
        ++counters_.pongs;
        counters_.last_rtt_s = now_s - ping_sent_s_;
        handler.on_pong(p.time_ms, ping_sent_s_, now_s);
      });
      break;
    case proto::MsgType::StatusLog:
      ok = deliver<proto::StatusLog>(f,
                                     [&](const proto::StatusLog& s) { handler.on_status_log(s); });
      break;
    case proto::MsgType::SonarMounts:
      ok = deliver<proto::SonarMounts>(
          f, [&](const proto::SonarMounts& m) { handler.on_sonar_mounts(m); });
      break;
    case proto::MsgType::SelfTestReport:
      ok = deliver<proto::SelfTestReport>(
          f, [&](const proto::SelfTestReport& r) { handler.on_self_test(r); });
      break;
    default:
      ++counters_.frames_ignored;
      break;
  }
  if (!ok) ++counters_.decode_errors;
}

void LinkSession::on_hello(const proto::Hello& h, double now_s, LinkHandler& handler) {
  ++counters_.hellos;
  const std::string refusal = handshake_refusal(h.protocol_version, h.schema_hash);
  if (!refusal.empty()) {
    linked_ = false;
    handshake_error_ = refusal;
    ++counters_.handshake_refusals;
    if (log_) log_(refusal);
    next_hello_request_s_ = now_s + cfg_.hello_request_period_s;
    return;
  }
  handshake_error_.clear();
  hello_ = h;
  linked_ = true;
  next_ping_s_ = now_s;
  handler.on_hello(h, now_s);
}

void LinkSession::request_hello_if_due(double now_s) {
  if (!linked_) request_hello(now_s);
}

void LinkSession::request_hello(double now_s) {
  if (now_s < next_hello_request_s_) return;
  proto::HelloRequest r;
  r.protocol_version = proto::kProtocolVersion;
  r.schema_hash = proto::kSchemaHash;
  send(r);
  next_hello_request_s_ = now_s + cfg_.hello_request_period_s;
}

void LinkSession::ping_if_due(double now_s) {
  if (!linked_ || now_s < next_ping_s_) return;
  proto::Ping p;
  p.token = ++ping_token_;
  send(p);
  ping_sent_s_ = now_s;
  ++counters_.pings_sent;
  next_ping_s_ = now_s + cfg_.ping_period_s;
}

void LinkSession::flush(std::vector<uint8_t>& tx_out) {
  counters_.bytes_tx += tx_.size();
  tx_out.insert(tx_out.end(), tx_.begin(), tx_.end());
  tx_.clear();
}

}  // namespace hm::link
