/// @file
/// Golden-trace replay (format and hash in hm/core/grid_trace.hpp).
#include "hm/core/grid_trace.hpp"

namespace hm {
namespace {

uint8_t record_len(uint8_t type) {
  switch (type) {
    case 'P':
      return 11;
    case 'S':
      return 5;
    case 'D':
      return 1;
    case 'V':
      return 3;
    default:
      return 0;
  }
}
inline uint16_t u16_at(const uint8_t* p) {
  return static_cast<uint16_t>(p[0] | (p[1] << 8));
}
inline int32_t i32_at(const uint8_t* p) {
  return static_cast<int32_t>(static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
                              (static_cast<uint32_t>(p[2]) << 16) |
                              (static_cast<uint32_t>(p[3]) << 24));
}

}  // namespace

SonarMount trace_ring_mount(uint8_t i) {
  const bam16_t a = static_cast<bam16_t>((i & 7u) * 8192u);
  return make_sonar_mount(mul_q15_i16(100, cos_q15(a)), mul_q15_i16(100, sin_q15(a)), a);
}

TraceReplay::TraceReplay(GridView& grid)
    : grid_(grid),
      vfh_(),
      stats_(),
      pose_{0, 0, 0},
      frame_(make_pose_frame(pose_)),
      hash_(2166136261u),
      strips_(0),
      buf_(),
      have_(0),
      header_done_(false),
      status_(Status::Ok) {
  grid_.clear();
  for (uint8_t i = 0; i < 8; ++i) mounts_[i] = trace_ring_mount(i);
}

Status TraceReplay::on_strip(void* ctx, const EvictedStrip& s) {
  TraceReplay* self = static_cast<TraceReplay*>(ctx);
  self->mix16(static_cast<uint16_t>(s.x0_cells));
  self->mix16(static_cast<uint16_t>(s.y0_cells));
  self->mix(s.axis);
  self->mix(s.len);
  for (uint8_t i = 0; i < (s.len + 1u) / 2u; ++i) self->mix(s.packed[i]);
  ++self->strips_;
  return Status::Ok;
}

Status TraceReplay::record() {
  const uint8_t* b = buf_;
  switch (b[0]) {
    case 'P': {
      pose_.x_mm = i32_at(b + 1);
      pose_.y_mm = i32_at(b + 5);
      pose_.heading_bam = u16_at(b + 9);
      frame_ = make_pose_frame(pose_);
      grid_.center_on(cell_of_mm(pose_.x_mm), cell_of_mm(pose_.y_mm), &TraceReplay::on_strip, this);
      return Status::Ok;
    }
    case 'S': {
      const RangeSample r{u16_at(b + 2), static_cast<Status>(b[4])};
      const Status st =
          sonar_update(grid_, frame_, mounts_[b[1] & 7u], r, kDefaultSonarModel, stats_);
      mix(static_cast<uint8_t>(st));
      return Status::Ok;
    }
    case 'D':
      grid_.decay();
      return Status::Ok;
    case 'V': {
      VfhResult out{0, 0, 0, 0};
      const Status st = vfh_.evaluate(grid_, cell_of_mm(pose_.x_mm), cell_of_mm(pose_.y_mm),
                                      u16_at(b + 1), pose_.heading_bam, kDefaultVfhParams, out);
      mix(static_cast<uint8_t>(st));
      mix16(out.steer_bam);
      mix16(out.speed_mm_s);
      mix(out.sector);
      return Status::Ok;
    }
    default:
      return Status::BadType;
  }
}

Status TraceReplay::feed(const uint8_t* bytes, size_t n) {
  for (size_t i = 0; i < n && status_ == Status::Ok; ++i) {
    buf_[have_++] = bytes[i];
    if (!header_done_) {
      if (have_ < 6) continue;
      if (buf_[0] != 'H' || buf_[1] != 'M' || buf_[2] != 'G' || buf_[3] != '1') {
        status_ = Status::Mismatch;
      } else if (buf_[4] != grid_.width() || buf_[5] != grid_.height()) {
        status_ = Status::BadLength;
      }
      header_done_ = true;
      have_ = 0;
      continue;
    }
    const uint8_t need = record_len(buf_[0]);
    if (need == 0) {
      status_ = Status::BadType;
    } else if (have_ == need) {
      status_ = record();
      have_ = 0;
    }
  }
  return status_;
}

uint32_t TraceReplay::finish() const {
  if (status_ != Status::Ok || have_ != 0 || !header_done_) return 0;
  uint32_t h = hash_;
  const uint32_t g = grid_.hash();
  for (uint8_t i = 0; i < 4; ++i) h = (h ^ static_cast<uint8_t>(g >> (8u * i))) * 16777619u;
  return h;
}

uint32_t replay_trace(GridView& grid, const uint8_t* trace, size_t len) {
  TraceReplay r(grid);
  r.feed(trace, len);
  return r.finish();
}

}  // namespace hm
