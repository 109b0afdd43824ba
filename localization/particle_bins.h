// The pose histogram of KLD-sampling and of the clustering of the estimate: bins of
// 0.5 m x 0.5 m x 10 degrees, the sizes of ROS amcl's pf_kdtree (and of Fox 2003's
// experiments). A bin is a packed 46-bit key. BinTable maps the occupied bins to dense ids
// (for clustering), BinSet only counts them (for KLD-sampling); both are open-addressing hash
// tables over the bins' xy columns, cleared in O(1) by a generation stamp, so a filter step
// allocates nothing once they have grown to the belief's size.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

namespace semloc {

inline constexpr double kBinSizeXyM = 0.5;
inline constexpr double kBinSizeYawRad = 10.0 * M_PI / 180.0;
inline constexpr int kYawBins = 36;  // 360 / 10: the yaw axis wraps around exactly

struct BinIndex {
  int32_t ix = 0, iy = 0, iyaw = 0;
};

// 20 bits each for x and y (offset binary: +-262 km at 0.5 m) and 6 for yaw: 46 bits, so a
// table slot has room for its generation stamp beside the key.
inline constexpr int kBinKeyBits = 46;
inline uint64_t PackBin(int32_t ix, int32_t iy, int32_t iyaw) {
  constexpr int32_t kOffset = 1 << 19;
  return (static_cast<uint64_t>(static_cast<uint32_t>(ix + kOffset) & 0xFFFFFu) << 26) |
         (static_cast<uint64_t>(static_cast<uint32_t>(iy + kOffset) & 0xFFFFFu) << 6) |
         static_cast<uint64_t>(static_cast<uint32_t>(iyaw) & 0x3Fu);
}
inline BinIndex UnpackBin(uint64_t key) {
  constexpr int32_t kOffset = 1 << 19;
  return {static_cast<int32_t>((key >> 26) & 0xFFFFFu) - kOffset,
          static_cast<int32_t>((key >> 6) & 0xFFFFFu) - kOffset,
          static_cast<int32_t>(key & 0x3Fu)};
}
// floor() for floats well inside the int range, without a libm call on plain x86-64.
inline int32_t FloorToInt(float v) {
  const int32_t t = static_cast<int32_t>(v);  // rounds toward zero
  return t - (v < static_cast<float>(t) ? 1 : 0);
}
// The bin of a pose with yaw in [-pi, pi].
inline uint64_t PoseBin(float x_m, float y_m, float yaw_rad) {
  constexpr float kInvXy = static_cast<float>(1.0 / kBinSizeXyM);
  constexpr float kInvYaw = static_cast<float>(1.0 / kBinSizeYawRad);
  constexpr float kPi = 3.14159265358979f;
  int32_t iyaw = static_cast<int32_t>((yaw_rad + kPi) * kInvYaw);
  iyaw = iyaw >= kYawBins ? iyaw - kYawBins : (iyaw < 0 ? iyaw + kYawBins : iyaw);
  return PackBin(FloorToInt(x_m * kInvXy), FloorToInt(y_m * kInvXy), iyaw);
}

// The occupied bins, grouped by column (the xy cell of a bin; a column holds up to 36 yaw
// bins as a bit mask). Columns live in an open-addressing hash table with linear probing at a
// load of at most 1/4, one 8-byte word per slot (the column key with the generation stamp
// above it, so clearing is O(1)). Neighbour searches go column by column: the 26 neighbours
// of all the bins of a column lie in 9 columns, found by 9 lookups instead of 26 per bin,
// and a column's yaw neighbours are bits of one word. The table grows with the number of
// columns (never shrinks), so it stays as small as the belief it holds: a converged cloud's
// few columns fit in a few cache lines.
class BinTable {
 public:
  // Empties the table for up to `max_entries` bins (grows the storage only when needed).
  void Reset(size_t max_entries);
  // The dense id (0, 1, 2, ... in order of first insertion) of the bin `key`; *inserted
  // tells whether the bin was new.
  int32_t Insert(uint64_t key, bool* inserted) {
    const int32_t c = InsertColumn(key >> kYawBits);
    const uint32_t yaw = static_cast<uint32_t>(key & kYawMask);
    const uint64_t bit = uint64_t{1} << yaw;
    if (column_mask_[static_cast<size_t>(c)] & bit) {
      *inserted = false;
      return column_bins_[static_cast<size_t>(c) * kYawBins + yaw];
    }
    column_mask_[static_cast<size_t>(c)] |= bit;
    const int32_t id = static_cast<int32_t>(bin_column_.size());
    column_bins_[static_cast<size_t>(c) * kYawBins + yaw] = id;
    bin_column_.push_back(c);
    bin_yaw_.push_back(static_cast<uint8_t>(yaw));
    *inserted = true;
    return id;
  }
  // The id of bin `key`, or -1.
  int32_t Find(uint64_t key) const {
    const int32_t c = FindColumn(key >> kYawBits);
    const uint32_t yaw = static_cast<uint32_t>(key & kYawMask);
    if (c < 0 || !((column_mask_[static_cast<size_t>(c)] >> yaw) & 1u)) return -1;
    return column_bins_[static_cast<size_t>(c) * kYawBins + yaw];
  }
  size_t size() const { return bin_column_.size(); }

  // Column access. Column ids are dense, in order of first insertion.
  size_t columns() const { return column_key_.size(); }
  int32_t FindColumn(int32_t ix, int32_t iy) const {
    return FindColumn(PackBin(ix, iy, 0) >> kYawBits);
  }
  BinIndex ColumnIndex(int32_t c) const {
    return UnpackBin(column_key_[static_cast<size_t>(c)] << kYawBits);
  }
  uint64_t ColumnMask(int32_t c) const { return column_mask_[static_cast<size_t>(c)]; }
  int32_t ColumnBin(int32_t c, int yaw) const {
    return column_bins_[static_cast<size_t>(c) * kYawBins + static_cast<size_t>(yaw)];
  }
  int32_t BinColumn(int32_t bin) const { return bin_column_[static_cast<size_t>(bin)]; }
  int BinYaw(int32_t bin) const { return bin_yaw_[static_cast<size_t>(bin)]; }

 private:
  static constexpr int kYawBits = 6;
  static constexpr uint64_t kYawMask = (uint64_t{1} << kYawBits) - 1;
  static constexpr int kColumnKeyBits = kBinKeyBits - kYawBits;  // 40
  static constexpr uint64_t kStampMask = ~((uint64_t{1} << kColumnKeyBits) - 1);

  size_t Home(uint64_t column_key) const {
    return static_cast<size_t>(((column_key ^ (column_key >> 19)) * 0x9E3779B97F4A7C15ull) >>
                               shift_);
  }
  int32_t FindColumn(uint64_t column_key) const {
    const uint64_t tagged = stamp_bits_ | column_key;
    for (size_t i = Home(column_key);; i = (i + 1) & mask_) {
      const Slot& slot = slots_[i];
      if (slot.word == tagged) return slot.id;
      if ((slot.word & kStampMask) != stamp_bits_) return -1;
    }
  }
  int32_t InsertColumn(uint64_t column_key) {
    const uint64_t tagged = stamp_bits_ | column_key;
    for (size_t i = Home(column_key);; i = (i + 1) & mask_) {
      Slot& slot = slots_[i];
      if (slot.word == tagged) return slot.id;
      if ((slot.word & kStampMask) != stamp_bits_) {
        const int32_t c = static_cast<int32_t>(column_key_.size());
        slot = {tagged, c};
        column_key_.push_back(column_key);
        column_mask_.push_back(0);
        column_bins_.resize(column_bins_.size() + kYawBins);
        if (4 * column_key_.size() > slots_.size()) Grow();
        return c;
      }
    }
  }
  // Doubles the slots and re-inserts the columns.
  void Grow();
  void Allocate(size_t slots);

  struct Slot {
    uint64_t word = 0;  // stamp << 40 | column key; stamp 0: never used
    int32_t id = -1;
  };
  std::vector<Slot> slots_;
  uint64_t stamp_ = 0;
  uint64_t stamp_bits_ = 0;
  int shift_ = 64;
  size_t mask_ = 0;
  std::vector<uint64_t> column_key_;    // by column id
  std::vector<uint64_t> column_mask_;   // occupied yaw bins, by column id
  std::vector<int32_t> column_bins_;    // bin id by (column id, yaw); valid where masked
  std::vector<int32_t> bin_column_;     // by bin id
  std::vector<uint8_t> bin_yaw_;        // by bin id
};

// The set of occupied bins alone, for KLD-sampling's count k: the same column hash table,
// with the column's yaw mask inside its slot, so one probe answers "is this bin new?".
class BinSet {
 public:
  // Empties the set (O(1); the storage only grows).
  void Reset();
  // Adds the bin; true when it was not in the set yet.
  bool Insert(uint64_t key) {
    const uint64_t column_key = key >> kYawBits;
    const uint64_t bit = uint64_t{1} << (key & kYawMask);
    const uint64_t tagged = stamp_bits_ | column_key;
    for (size_t i = Home(column_key);; i = (i + 1) & mask_) {
      Slot& slot = slots_[i];
      if (slot.word == tagged) {
        if (slot.yaw_mask & bit) return false;
        slot.yaw_mask |= bit;
        ++bins_;
        return true;
      }
      if ((slot.word & kStampMask) != stamp_bits_) {
        slot = {tagged, bit};
        ++bins_;
        if (4 * ++columns_ > slots_.size()) Grow();
        return true;
      }
    }
  }
  size_t size() const { return bins_; }

 private:
  static constexpr int kYawBits = 6;
  static constexpr uint64_t kYawMask = (uint64_t{1} << kYawBits) - 1;
  static constexpr int kColumnKeyBits = kBinKeyBits - kYawBits;
  static constexpr uint64_t kStampMask = ~((uint64_t{1} << kColumnKeyBits) - 1);
  struct Slot {
    uint64_t word = 0;      // stamp << 40 | column key; stamp 0: never used
    uint64_t yaw_mask = 0;  // occupied yaw bins of the column
  };
  size_t Home(uint64_t column_key) const {
    return static_cast<size_t>(((column_key ^ (column_key >> 19)) * 0x9E3779B97F4A7C15ull) >>
                               shift_);
  }
  void Grow();

  std::vector<Slot> slots_;
  uint64_t stamp_ = 0;
  uint64_t stamp_bits_ = 0;
  int shift_ = 64;
  size_t mask_ = 0;
  size_t bins_ = 0;
  size_t columns_ = 0;
};

}  // namespace semloc
