/// @file
/// Finds changed parts of the grid window for GridDelta messages without a shadow copy: the
/// window is cut into physical blocks of kDeltaBlockW x kDeltaBlockH cells (at most kDeltaCells, so
/// one block always fits one GridDelta) and a 16-bit polynomial checksum of every block is kept
/// (with HM_CFG_APP_DELTA_SUM_BITS 8, an 8-bit fold of it: DeltaSum).
/// next_delta() scans blocks round-robin; the first whose checksum changed is sent with all its
/// observed cells. Blocks are physical (torus) blocks, so scrolling the window moves no checksum:
/// only the blocks of an evicted row/column change (they are cleared). Because those cells now
/// stand for other world cells, on_scroll() marks their blocks for a forced resend: otherwise a
/// new observation that happens to restore a block's old bytes would never be reported.
#pragma once
#include <stdint.h>

#include "hm/app/app_config.hpp"
#include "hm/core/grid.hpp"
#include "hm/proto/messages.hpp"

namespace hm {
namespace app {

namespace detail {
/// Block area for width @p bw (a divisor of the window width, even) and the largest divisor of
/// the height that keeps bw * bh <= cells.
constexpr uint8_t best_bh(uint8_t bw, uint8_t h, uint8_t cells) {
  uint8_t best = 0;
  for (uint8_t bh = 1; bh <= h; ++bh) {
    if (h % bh == 0 && bw * bh <= cells) best = bh;
  }
  return best;
}
/// Block width: the even divisor of @p w (<= 16) giving the largest block of at most @p cells.
constexpr uint8_t best_bw(uint8_t w, uint8_t h, uint8_t cells) {
  uint8_t best = 2;
  for (uint8_t bw = 2; bw <= 16 && bw <= w; bw = static_cast<uint8_t>(bw + 2)) {
    if (w % bw == 0 && bw * best_bh(bw, h, cells) > best * best_bh(best, h, cells)) best = bw;
  }
  return best;
}
}  // namespace detail

constexpr uint8_t kDeltaBlockW = detail::best_bw(kGridW, kGridH, kDeltaCells);
constexpr uint8_t kDeltaBlockH = detail::best_bh(kDeltaBlockW, kGridH, kDeltaCells);
constexpr uint8_t kDeltaBlocksX = kGridW / kDeltaBlockW;
constexpr uint8_t kDeltaBlocksY = kGridH / kDeltaBlockH;
constexpr uint16_t kDeltaBlocks = static_cast<uint16_t>(kDeltaBlocksX * kDeltaBlocksY);
static_assert(kDeltaBlockH >= 1 && kDeltaBlockW * kDeltaBlockH <= kDeltaCells, "delta block");

/// Stored per-block checksum, HM_CFG_APP_DELTA_SUM_BITS wide: block_sum() itself (16), or its two
/// bytes added mod 256 (8; see the rationale in delta_tracker.cpp).
#if HM_CFG_APP_DELTA_SUM_BITS == 8
typedef uint8_t DeltaSum;
static_assert(kDeltaBlockW * kDeltaBlockH <= 16,
              "8-bit sums catch every single-cell change only up to 8 bytes");
#else
typedef uint16_t DeltaSum;
#endif

/// A changed block as next_delta() reports it: a GridDelta's fields with room for the kDeltaCells
/// cells of one block (a proto::GridDelta holds 38 cells, 119 B on the sender's stack).
struct DeltaBlock {
  int16_t origin_x_cells;
  int16_t origin_y_cells;
  uint8_t count;
  proto::CellValue cells[kDeltaCells];
};

/// Block checksums of the board's window and the scan cursor.
class DeltaTracker {
 public:
  DeltaTracker() { reset(); }
  /// Forgets all checksums as "all blocks unobserved" (matches a freshly cleared window).
  void reset();
  /// Marks every block of @p grid changed (stores the complement of its checksum), so the next
  /// passes resend the whole window (MapSnapshotRequest).
  void invalidate_all(const GridView& grid);
  /// Scans at most @p max_blocks blocks from the cursor. For the first changed block, records
  /// its new checksum and fills *@p out with the window origin and the block's observed cells,
  /// then returns true (a changed block with no observed cell left is recorded silently and the
  /// scan goes on). Returns false when none of the scanned blocks changed. @p grid must be a
  /// kGridW x kGridH window.
  bool next_delta(const GridView& grid, uint16_t max_blocks, DeltaBlock* out);
  /// next_delta() into a GridDelta message.
  bool next_delta(const GridView& grid, uint16_t max_blocks, proto::GridDelta* out);

  /// Call after @p grid scrolled from origin (@p old_x, @p old_y): marks every block holding a
  /// row or column that entered the window for resending at its next check.
  void on_scroll(const GridView& grid, int16_t old_x, int16_t old_y);

  /// Polynomial checksum (h * 31 + byte) of block @p b of @p grid (exposed for tests).
  static uint16_t block_sum(const GridView& grid, uint16_t b);
  /// The value kept for a block whose block_sum() is @p sum: @p sum (16-bit sums) or
  /// (low byte + high byte) mod 256 (8-bit sums).
  static DeltaSum stored_sum(uint16_t sum) {
#if HM_CFG_APP_DELTA_SUM_BITS == 8
    return static_cast<DeltaSum>(sum + (sum >> 8));
#else
    return sum;
#endif
  }

 private:
  template <typename Out>
  bool scan(const GridView& grid, uint16_t max_blocks, Out* out);
  void mark(uint16_t b) {
    forced_[b >> 3] = static_cast<uint8_t>(forced_[b >> 3] | (1u << (b & 7u)));
  }
  DeltaSum sums_[kDeltaBlocks];
  uint8_t forced_[(kDeltaBlocks + 7u) / 8u];  ///< bit per block: send at the next check
  uint16_t cursor_;
};

}  // namespace app
}  // namespace hm
