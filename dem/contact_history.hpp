// The spring law's per-contact state (Tangential::spring, dem/contact_law.hpp): each touching pair's
// tangential spring, and each grain's springs against the cylinder and the two caps. Allocated and
// touched only under that law; the other laws have no per-contact state.
//
// A pair's spring belongs to the pair's grain of the smaller id, stored with that grain and keyed by
// the other's id, as the displacement of the owner's contact point from the other's: ids are the
// grains' identities across every re-sort, so the springs follow the grains through list rebuilds
// and reorderings (permute, with the grains' sort) whatever the lists hold. A spring is live while
// its contact touches: each evaluation of a step stamps the springs it uses with the step, and a
// spring not stamped at the step before is a contact that came apart, begun again at zero.
#pragma once

#include "dem/contact_law.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace drumseg::dem {

class ContactHistory {
public:
  // The springs a grain holds at most: more than a large grain's touching neighbours at the paper's
  // radius ratio of 2 (about 26 small grains fit around a large one).
  static constexpr int capacity = 32;
  struct Entry {
    std::int64_t partner = -1;  // the other grain's id
    std::int64_t step = -1;     // the step of the last evaluation that used it
    Spring xi;
  };
  struct WallSprings {
    Spring cylinder, low, high;
  };
  // A live pair spring as a checkpoint stores it: the owner by its index in the grains' order.
  struct Row {
    std::int64_t owner, partner, step;
    Spring xi;
  };

  // n grains; the springs of grains [0, min(n, size())) are kept (grains are only ever appended).
  void resize(std::size_t n);
  std::size_t size() const { return count_.size(); }

  // The spring of owner's contact with grain `partner` if it was used at step `live` or later, else
  // nullptr (a contact that begins now, at zero).
  const Spring* find(std::int32_t owner, std::int64_t partner, std::int64_t live) const;
  // The entry of owner's contact with `partner` for the evaluation of step `step`: its live spring,
  // or a new one at zero in a slot whose contact came apart before step - 1; nullptr where the grain
  // holds `capacity` live springs (overflowed() then says so).
  Entry* claim(std::int32_t owner, std::int64_t partner, std::int64_t step);
  bool overflowed() const { return overflow_; }

  WallSprings& walls(std::size_t grain) { return walls_[grain]; }
  const WallSprings& walls(std::size_t grain) const { return walls_[grain]; }

  // The grains re-sorted: grain k is grain order[k] of before.
  void permute(const std::int32_t* order);

  // The springs used at step `step` (a checkpoint's), and the state from them and each grain's wall
  // springs (in the grains' order), as a checkpoint restores it.
  std::vector<Row> rows(std::int64_t step) const;
  void assign(std::size_t n, const std::vector<Row>& rows, std::vector<WallSprings> walls);

private:
  std::vector<Entry> entries_;       // capacity a grain
  std::vector<std::uint8_t> count_;  // entries in use a grain, live or not
  std::vector<WallSprings> walls_;
  std::vector<Entry> entries_scratch_;
  std::vector<std::uint8_t> count_scratch_;
  std::vector<WallSprings> walls_scratch_;
  bool overflow_ = false;
};

// What a pass of the spring law needs: the state, the grains' ids in the current order, the step of
// the evaluation and its dt. `commit`: the evaluation of a step, which stretches the springs by v_s
// dt and stores them; else (forces at the current state, Engine::compute_forces) the springs of the
// current step are read, neither stretched nor stored.
struct SpringStep {
  ContactHistory* history;
  const std::int64_t* id;
  std::int64_t step;
  double dt;
  bool commit;
};

}  // namespace drumseg::dem
