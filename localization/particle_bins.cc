#include "localization/particle_bins.h"

#include <algorithm>
#include <bit>

namespace semloc {

void BinTable::Allocate(size_t slots) {
  slots_.assign(slots, Slot{});
  mask_ = slots - 1;
  shift_ = 64 - std::countr_zero(slots);
}

void BinTable::Reset(size_t max_entries) {
  constexpr uint64_t kStamps = uint64_t{1} << (64 - kColumnKeyBits);
  if (slots_.empty()) {
    Allocate(256);
    stamp_ = 0;
  }
  // Stamp 0 marks never-used slots; after the last stamp, clear for real once.
  if (++stamp_ == kStamps) {
    std::fill(slots_.begin(), slots_.end(), Slot{});
    stamp_ = 1;
  }
  stamp_bits_ = stamp_ << kColumnKeyBits;
  column_key_.clear();
  column_mask_.clear();
  column_bins_.clear();
  bin_column_.clear();
  bin_yaw_.clear();
  bin_column_.reserve(max_entries);
  bin_yaw_.reserve(max_entries);
}

void BinTable::Grow() {
  Allocate(2 * slots_.size());
  stamp_ = 1;
  stamp_bits_ = stamp_ << kColumnKeyBits;
  for (size_t c = 0; c < column_key_.size(); ++c) {
    for (size_t i = Home(column_key_[c]);; i = (i + 1) & mask_) {
      if (slots_[i].word == 0) {
        slots_[i] = {stamp_bits_ | column_key_[c], static_cast<int32_t>(c)};
        break;
      }
    }
  }
}

void BinSet::Reset() {
  constexpr uint64_t kStamps = uint64_t{1} << (64 - kColumnKeyBits);
  if (slots_.empty()) {
    slots_.assign(256, Slot{});
    mask_ = slots_.size() - 1;
    shift_ = 64 - std::countr_zero(slots_.size());
  }
  if (++stamp_ == kStamps) {
    std::fill(slots_.begin(), slots_.end(), Slot{});
    stamp_ = 1;
  }
  stamp_bits_ = stamp_ << kColumnKeyBits;
  bins_ = 0;
  columns_ = 0;
}

void BinSet::Grow() {
  std::vector<Slot> old;
  old.swap(slots_);
  slots_.assign(2 * old.size(), Slot{});
  mask_ = slots_.size() - 1;
  shift_ = 64 - std::countr_zero(slots_.size());
  const uint64_t new_bits = uint64_t{1} << kColumnKeyBits;  // stamp 1
  for (const Slot& o : old) {
    if ((o.word & kStampMask) != stamp_bits_) continue;  // not of the current generation
    const uint64_t column_key = o.word & ~kStampMask;
    for (size_t i = Home(column_key);; i = (i + 1) & mask_) {
      if (slots_[i].word == 0) {
        slots_[i] = {new_bits | column_key, o.yaw_mask};
        break;
      }
    }
  }
  stamp_ = 1;
  stamp_bits_ = new_bits;
}

}  // namespace semloc
