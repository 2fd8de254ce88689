// Link fault injection: FaultPeer and FaultConfig (see fault_peer.hpp; no firmware here, so
// the run pipeline shares it across firmware configurations).
#include "hm/sim/fault_peer.hpp"

#include <algorithm>
#include <cstdio>

namespace hm::sim {

FaultConfig FaultConfig::uniform(double rate) {
  FaultConfig c;
  c.drop_rate = c.flip_rate = c.dup_rate = c.insert_rate = rate / 4.0;
  return c;
}

bool FaultConfig::any() const {
  return drop_rate > 0.0 || flip_rate > 0.0 || dup_rate > 0.0 || insert_rate > 0.0 ||
         (burst_rate > 0.0 && burst_bytes > 0);
}

int64_t FaultPeer::SeqExt::extend(uint16_t raw) {
  if (!have) {
    have = true;
    high = raw;
    return raw;
  }
  const int16_t diff =
      static_cast<int16_t>(static_cast<uint16_t>(raw - static_cast<uint16_t>(high)));
  const int64_t ext = high + diff;
  if (ext > high) high = ext;
  return ext;
}

FaultPeer::FaultPeer(LinkPeer* inner, FaultConfig up, FaultConfig down, uint64_t seed)
    : inner_(inner), up_cfg_(up), down_cfg_(down), rng_(seed) {}

void FaultPeer::set_faults(const FaultConfig& up, const FaultConfig& down) {
  up_cfg_ = up;
  down_cfg_ = down;
  burst_left_up_ = burst_left_down_ = 0;
}

void FaultPeer::on_firmware_reset(bool numbering_continues) {
  if (!numbering_continues) {
    ++boot_;
    sent_ext_ = SeqExt{};
    delivered_ext_ = SeqExt{};
  }
  up_tap_.clean.reset();  // the clean stream restarts with the firmware's delimiter
}

void FaultPeer::corrupt(const FaultConfig& cfg, FaultCounters& c, const uint8_t* data, size_t n,
                        std::vector<uint8_t>& out) {
  c.bytes_in += n;
  const size_t before = out.size();
  uint32_t& burst_left = &c == &up_ ? burst_left_up_ : burst_left_down_;
  if (!cfg.any() && burst_left == 0) {
    out.insert(out.end(), data, data + n);
    c.bytes_out += n;
    return;
  }
  auto chance = [this](double p) { return p > 0.0 && rng_.bernoulli(p); };
  auto random_byte = [this]() { return static_cast<uint8_t>(rng_.next_u64() & 0xFFu); };
  for (size_t i = 0; i < n; ++i) {
    uint8_t b = data[i];
    if (burst_left == 0 && cfg.burst_bytes > 0 && chance(cfg.burst_rate)) {
      ++c.bursts;
      burst_left = cfg.burst_bytes;
    }
    if (burst_left > 0) {
      --burst_left;
      ++c.burst_bytes;
      out.push_back(random_byte());
      continue;
    }
    if (chance(cfg.insert_rate)) {
      ++c.inserted;
      out.push_back(random_byte());
    }
    if (chance(cfg.drop_rate)) {
      ++c.dropped;
      continue;
    }
    if (chance(cfg.flip_rate)) {
      ++c.flipped;
      b = static_cast<uint8_t>(b ^ (1u << (rng_.next_u64() & 7u)));
    }
    out.push_back(b);
    if (chance(cfg.dup_rate)) {
      ++c.duplicated;
      out.push_back(b);
    }
  }
  c.bytes_out += out.size() - before;
}

void FaultPeer::watch_clean(Tap& t, StreamWatch& w, const uint8_t* data, size_t n, bool strips) {
  for (size_t i = 0; i < n; ++i) {
    proto::Frame f;
    if (t.clean.push(data[i], &f) != Status::Ok) continue;
    ++w.frames_sent;
    if (strips && f.type == proto::MsgType::GridStrip) {
      proto::GridStrip s;
      if (proto::decode_message(f, &s) == Status::Ok)
        strips_sent_.insert({boot_, sent_ext_.extend(s.strip_seq)});
    }
  }
}

void FaultPeer::watch_dirty(Tap& t, StreamWatch& w, const uint8_t* data, size_t n, double now_s,
                            bool strips) {
  for (size_t i = 0; i < n; ++i) {
    proto::Frame f;
    const Status s = t.dirty.push(data[i], &f);
    if (s == Status::Empty) continue;
    if (s != Status::Ok) {
      ++w.frames_rejected;
      if (t.rejected_run == 0) t.run_start_s = now_s;
      ++t.rejected_run;
      continue;
    }
    ++w.frames_delivered;
    if (t.rejected_run > 0) {
      ++w.garbage_runs;
      if (t.rejected_run > w.max_rejected_run) w.max_rejected_run = t.rejected_run;
      const double dt = now_s - t.run_start_s;
      w.resync_s_sum += dt;
      if (dt > w.resync_s_max) w.resync_s_max = dt;
      t.rejected_run = 0;
    }
    if (strips && f.type == proto::MsgType::GridStrip) {
      proto::GridStrip g;
      if (proto::decode_message(f, &g) == Status::Ok)
        strips_delivered_.insert({boot_, delivered_ext_.extend(g.strip_seq)});
    }
  }
}

void FaultPeer::from_firmware(const uint8_t* data, size_t n, double now_s) {
  watch_clean(up_tap_, up_watch_, data, n, true);
  scratch_.clear();
  corrupt(up_cfg_, up_, data, n, scratch_);
  watch_dirty(up_tap_, up_watch_, scratch_.data(), scratch_.size(), now_s, true);
  if (inner_ != nullptr) inner_->from_firmware(scratch_.data(), scratch_.size(), now_s);
}

void FaultPeer::to_firmware(double now_s, std::vector<uint8_t>& out) {
  std::vector<uint8_t> clean;
  if (inner_ != nullptr) inner_->to_firmware(now_s, clean);
  if (clean.empty()) return;
  watch_clean(down_tap_, down_watch_, clean.data(), clean.size(), false);
  const size_t before = out.size();
  corrupt(down_cfg_, down_, clean.data(), clean.size(), out);
  watch_dirty(down_tap_, down_watch_, out.data() + before, out.size() - before, now_s, false);
}

std::vector<std::pair<uint32_t, int64_t>> FaultPeer::strips_never_delivered() const {
  std::vector<std::pair<uint32_t, int64_t>> out;
  for (const auto& s : strips_sent_) {
    if (strips_delivered_.count(s) == 0) out.push_back(s);
  }
  return out;
}

std::vector<std::pair<uint32_t, int64_t>> FaultPeer::strips_never_sent() const {
  std::vector<std::pair<uint32_t, int64_t>> out;
  std::map<uint32_t, int64_t> high;
  for (const auto& s : strips_sent_) high[s.first] = std::max(high[s.first], s.second);
  for (const auto& [boot, h] : high) {
    for (int64_t k = 0; k <= h; ++k) {
      if (strips_sent_.count({boot, k}) == 0) out.push_back({boot, k});
    }
  }
  return out;
}

}  // namespace hm::sim
