// Grid change detection by block checksums (see delta_tracker.hpp).
#include "hm/app/delta_tracker.hpp"

#include <string.h>

#include "hm/core/himm.hpp"
#include "hm/core/util.hpp"

namespace hm {
namespace app {
void DeltaTracker::reset() {
  memset(sums_, 0, sizeof(sums_));
  memset(forced_, 0, sizeof(forced_));
  cursor_ = 0;
}

void DeltaTracker::on_scroll(const GridView& grid, int16_t old_x, int16_t old_y) {
  const int32_t dx = static_cast<int32_t>(grid.origin_x()) - old_x;
  const int32_t dy = static_cast<int32_t>(grid.origin_y()) - old_y;
  if (abs32(dx) >= kGridW || abs32(dy) >= kGridH) {
    memset(forced_, 0xFF, sizeof(forced_));
    return;
  }
  // Entered world columns: the last dx of the new window (dx > 0) or the first -dx (dx < 0).
  for (int32_t k = 0; k < abs32(dx); ++k) {
    const int32_t x = dx > 0 ? grid.origin_x() + kGridW - 1 - k : grid.origin_x() + k;
    const uint8_t bx = static_cast<uint8_t>(grid.phys_x(static_cast<int16_t>(x)) / kDeltaBlockW);
    for (uint8_t by = 0; by < kDeltaBlocksY; ++by)
      mark(static_cast<uint16_t>(by * kDeltaBlocksX + bx));
  }
  for (int32_t k = 0; k < abs32(dy); ++k) {
    const int32_t y = dy > 0 ? grid.origin_y() + kGridH - 1 - k : grid.origin_y() + k;
    const uint8_t by = static_cast<uint8_t>(grid.phys_y(static_cast<int16_t>(y)) / kDeltaBlockH);
    for (uint8_t bx = 0; bx < kDeltaBlocksX; ++bx)
      mark(static_cast<uint16_t>(by * kDeltaBlocksX + bx));
  }
}

void DeltaTracker::invalidate_all(const GridView& grid) {
  for (uint16_t b = 0; b < kDeltaBlocks; ++b)
    sums_[b] = static_cast<DeltaSum>(~stored_sum(block_sum(grid, b)));
}

uint16_t DeltaTracker::block_sum(const GridView& grid, uint16_t b) {
  const uint8_t bx = static_cast<uint8_t>(b % kDeltaBlocksX);
  const uint8_t by = static_cast<uint8_t>(b / kDeltaBlocksX);
  uint16_t h = 0;
  for (uint8_t r = 0; r < kDeltaBlockH; ++r) {
    const uint8_t* row =
        grid.row(static_cast<uint8_t>(by * kDeltaBlockH + r)) + bx * (kDeltaBlockW / 2u);
    for (uint8_t k = 0; k < kDeltaBlockW / 2u; ++k) {
      h = static_cast<uint16_t>(static_cast<uint16_t>(h << 5) - h + row[k]);  // h * 31 + byte
    }
  }
  return h;
}

bool DeltaTracker::next_delta(const GridView& grid, uint16_t max_blocks, DeltaBlock* out) {
  return scan(grid, max_blocks, out);
}

bool DeltaTracker::next_delta(const GridView& grid, uint16_t max_blocks, proto::GridDelta* out) {
  return scan(grid, max_blocks, out);
}

template <typename Out>
bool DeltaTracker::scan(const GridView& grid, uint16_t max_blocks, Out* out) {
  const uint8_t px0 = grid.phys_x(grid.origin_x());
  const uint8_t py0 = grid.phys_y(grid.origin_y());
  for (uint16_t n = 0; n < max_blocks && n < kDeltaBlocks; ++n) {
    const uint16_t b = cursor_;
    cursor_ = static_cast<uint16_t>(cursor_ + 1u == kDeltaBlocks ? 0u : cursor_ + 1u);
    const DeltaSum sum = stored_sum(block_sum(grid, b));
    const uint8_t bit = static_cast<uint8_t>(1u << (b & 7u));
    if (sum == sums_[b] && (forced_[b >> 3] & bit) == 0) continue;
    sums_[b] = sum;
    forced_[b >> 3] = static_cast<uint8_t>(forced_[b >> 3] & ~bit);
    out->origin_x_cells = grid.origin_x();
    out->origin_y_cells = grid.origin_y();
    out->count = 0;
    const uint8_t bx = static_cast<uint8_t>(b % kDeltaBlocksX);
    const uint8_t by = static_cast<uint8_t>(b / kDeltaBlocksX);
    for (uint8_t r = 0; r < kDeltaBlockH; ++r) {
      const uint8_t py = static_cast<uint8_t>(by * kDeltaBlockH + r);
      const uint8_t* row = grid.row(py);
      // Window row of physical row py: (py - py0) mod H.
      const uint16_t wy = static_cast<uint16_t>(py >= py0 ? py - py0 : py + kGridH - py0);
      for (uint8_t c = 0; c < kDeltaBlockW; ++c) {
        const uint8_t px = static_cast<uint8_t>(bx * kDeltaBlockW + c);
        const uint8_t byte = row[px >> 1];
        const uint8_t code =
            (px & 1u) ? static_cast<uint8_t>(byte >> 4) : static_cast<uint8_t>(byte & 0x0Fu);
        if (!code_observed(code)) continue;
        const uint16_t wx = static_cast<uint16_t>(px >= px0 ? px - px0 : px + kGridW - px0);
        proto::CellValue& cv = out->cells[out->count++];
        cv.cell_index = static_cast<uint16_t>(wy * kGridW + wx);
        cv.value = count_from_code(code);
      }
    }
    if (out->count > 0) return true;
  }
  return false;
}

}  // namespace app
}  // namespace hm

// Rationale: a shadow copy of the window would double its RAM (4.5 KB on the ATmega2560); block
// checksums cost 2 bytes per block (an 8-bit one missed about one block change in 256 when several
// cells of a block change between two checks, which is the normal case near the robot). The
// checksum is the polynomial hash h = h * 31 + byte (mod 2^16): the hash of a block is
// sum(byte_i * 31^(n-1-i)), so a single changed byte (one or two cells) always changes it (31^k is
// odd), and two equal byte changes d apart never cancel (1 + 31^d is never 0 mod 2^9, which
// covers every change of at most 255). A rotate-xor hash was tried first and failed exactly that
// way: rotations repeat every 16 bytes, so two equal edits 16 bytes apart cancelled. Other
// coincidences have probability ~2^-16 and are repaired by the block's next change or a
// MapSnapshotRequest. h * 31 is a shift and a subtraction: no library call on AVR.
// The all-unknown block (all zero bytes) hashes to 0, which is what reset() stores.
// 8-bit sums (HM_CFG_APP_DELTA_SUM_BITS 8, the 2 KB boards) keep (low + high byte) of the same hash
// mod 256. The low byte alone is the hash mod 2^8, where 1 + 31^d is a multiple of 32 for odd d:
// two equal high-nibble changes an odd number of bytes apart always cancel, and a simulated sonar
// ray (several cells -1 along a block column) was missed 12% of the time. Adding the high byte
// mixes the upper bits back in: every single-cell change is still caught for blocks of up to 8
// bytes (checked exhaustively: the static_assert in the header), and multi-cell changes are
// missed under 1% of the time (0.3-0.7% for simulated rays, random and equal edits; the 1/256
// floor of any 8-bit sum is 0.4%).
