#include "dem/contact_history.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace drumseg::dem {

void ContactHistory::resize(std::size_t n) {
  entries_.resize(n * capacity);
  count_.resize(n, 0);
  walls_.resize(n);
}

const Spring* ContactHistory::find(std::int32_t owner, std::int64_t partner, std::int64_t live) const {
  const Entry* e = entries_.data() + static_cast<std::size_t>(owner) * capacity;
  for (int k = 0; k < count_[owner]; ++k)
    if (e[k].partner == partner) return e[k].step >= live ? &e[k].xi : nullptr;
  return nullptr;
}

ContactHistory::Entry* ContactHistory::claim(std::int32_t owner, std::int64_t partner, std::int64_t step) {
  Entry* e = entries_.data() + static_cast<std::size_t>(owner) * capacity;
  Entry* free = nullptr;
  const int used = count_[owner];
  for (int k = 0; k < used; ++k) {
    if (e[k].partner == partner) {
      if (e[k].step < step - 1) e[k].xi = {};
      return &e[k];
    }
    if (!free && e[k].step < step - 1) free = &e[k];
  }
  if (!free) {
    if (used == capacity) {
      overflow_ = true;
      return nullptr;
    }
    free = &e[used];
    ++count_[owner];
  }
  *free = {partner, step, {}};
  return free;
}

void ContactHistory::permute(const std::int32_t* order) {
  const std::size_t n = count_.size();
  entries_scratch_.resize(entries_.size());
  count_scratch_.resize(n);
  walls_scratch_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t from = static_cast<std::size_t>(order[k]);
    std::copy_n(entries_.begin() + from * capacity, count_[from], entries_scratch_.begin() + k * capacity);
    count_scratch_[k] = count_[from];
    walls_scratch_[k] = walls_[from];
  }
  entries_.swap(entries_scratch_);
  count_.swap(count_scratch_);
  walls_.swap(walls_scratch_);
}

std::vector<ContactHistory::Row> ContactHistory::rows(std::int64_t step) const {
  // A grain's springs by partner id, so that the rows are the same whichever slots they took.
  std::vector<Row> out;
  for (std::size_t g = 0; g < count_.size(); ++g) {
    const std::size_t first = out.size();
    for (int k = 0; k < count_[g]; ++k) {
      const Entry& e = entries_[g * capacity + k];
      if (e.step >= step) out.push_back({static_cast<std::int64_t>(g), e.partner, e.step, e.xi});
    }
    std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(),
              [](const Row& a, const Row& b) { return a.partner < b.partner; });
  }
  return out;
}

void ContactHistory::assign(std::size_t n, const std::vector<Row>& rows, std::vector<WallSprings> walls) {
  if (walls.size() != n) throw std::invalid_argument("contact history: wall springs for " + std::to_string(walls.size()) +
                                                     " grains, not " + std::to_string(n));
  entries_.assign(n * capacity, Entry{});
  count_.assign(n, 0);
  walls_ = std::move(walls);
  overflow_ = false;
  for (const Row& r : rows) {
    if (r.owner < 0 || static_cast<std::size_t>(r.owner) >= n || count_[r.owner] == capacity)
      throw std::invalid_argument("contact history: a spring of grain index " + std::to_string(r.owner) +
                                  " outside the grains or beyond a grain's capacity");
    entries_[static_cast<std::size_t>(r.owner) * capacity + count_[r.owner]++] = {r.partner, r.step, r.xi};
  }
}

}  // namespace drumseg::dem
