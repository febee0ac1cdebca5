// A Verlet neighbour list on top of the cell list: all pairs within cutoff + skin, rebuilt only
// when some particle has moved more than half the skin since the last build (then no pair can
// have come from beyond cutoff + skin to within cutoff). Between rebuilds the list is reused
// unchanged; pair_loop recomputes every displacement by the minimum image, so wrapped positions
// are fine.
//
// Requirement: cutoff + skin <= half the box length along every periodic axis (checked by the
// cell list). No allocation in update() once the capacities are reached.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "mrfluid/core/box.hpp"
#include "mrfluid/core/errors.hpp"
#include "mrfluid/core/index_pair.hpp"
#include "mrfluid/core/parallel.hpp"
#include "mrfluid/dem/cell_list.hpp"

namespace mrfluid {

template <int Dim, class Real = double>
class verlet_list {
 public:
  using box_type = periodic_box<Dim, Real>;
  using vector = typename box_type::vector;

  /// skin = 0 rebuilds at every update (a plain cell-list search).
  verlet_list(const box_type& box, Real cutoff, Real skin)
      : cells_(box, checked(cutoff, skin)), cutoff_(cutoff), skin_(skin) {}

  /// Rebuilds when needed (first call, particle count changed, or a displacement > skin/2);
  /// returns whether it rebuilt. With a lookahead ℓ < skin/2 the list stays complete for any
  /// further displacement of up to ℓ per particle (it rebuilds past skin/2 - ℓ): what a caller
  /// needs that evaluates forces inside the coming step (collision sub-stepping).
  bool update(std::span<const vector> x, Real lookahead = Real(0)) {
    if (needs_rebuild(x, lookahead)) {
      rebuild(x);
      return true;
    }
    return false;
  }

  void rebuild(std::span<const vector> x) {
    cells_.find_pairs(x, pairs_);
    reference_.assign(x.begin(), x.end());
    ++rebuilds_;
    valid_ = true;
    source_rebuild_ = own_search;
  }

  /// Whether `wider` can stand in for this list's own search: it spans at least this cutoff, and
  /// its box has this box's extent and is periodic wherever this one is (a more periodic box
  /// finds every pair this one would: its minimum image is never longer).
  [[nodiscard]] bool can_follow(const verlet_list& wider) const noexcept {
    if (!(wider.cutoff_ >= cutoff_)) return false;
    for (int a = 0; a < Dim; ++a) {
      if (box().lower()[a] != wider.box().lower()[a] || box().upper()[a] != wider.box().upper()[a])
        return false;
      if (box().periodic(a) && !wider.box().periodic(a)) return false;
    }
    return true;
  }

  /// Takes this list from a wider one (the magnetic list: coupled_stepper) instead of a search of
  /// its own, re-filtered only when `wider` has been rebuilt since: its pairs closer than
  /// cutoff + wider.skin() at wider's reference positions, in wider's order. That list stays
  /// complete exactly as long as `wider` does (no particle has moved wider.skin() / 2), so the
  /// caller keeps `wider` up to date and this list needs no displacement check of its own; a
  /// rebuild of wider's costs one pass over its pairs instead of a cell-list search. Requires
  /// can_follow(wider) (invalid_parameter otherwise). Returns whether it re-filtered.
  bool follow(const verlet_list& wider) {
    if (valid_ && source_rebuild_ == wider.rebuilds_ && reference_.size() == wider.reference_.size())
      return false;
    require(can_follow(wider), "verlet_list.follow (the wider list's cutoff and box)", wider.cutoff_,
            "must span this list's cutoff " + std::to_string(cutoff_) +
                " in a box of the same extent, periodic wherever this one is");
    require(wider.valid_, "verlet_list.follow (the wider list)", "not built", "update the wider list first");
    const Real range = cutoff_ + wider.skin_, range2 = range * range;
    const detail::image_folder<Dim, Real> fold(box());
    const std::vector<vector>& x = wider.reference_;
    pairs_.clear();
    for (const index_pair& pr : wider.pairs_)
      if (fold.minimum_image(x[pr.i], x[pr.j]).squaredNorm() < range2) pairs_.push_back(pr);
    reference_ = x;
    ++rebuilds_;
    valid_ = true;
    source_rebuild_ = wider.rebuilds_;
    return true;
  }

  [[nodiscard]] bool needs_rebuild(std::span<const vector> x, Real lookahead = Real(0)) const {
    if (!valid_ || x.size() != reference_.size() || skin_ == Real(0)) return true;
    const Real limit = Real(0.5) * skin_ - lookahead;
    if (!(limit > Real(0))) return true;
    const Real limit2 = limit * limit;
    const detail::image_folder<Dim, Real> fold(cells_.box());
    if (chunk_count(x.size(), particles_per_chunk) <= 1) {
      for (std::size_t i = 0; i < x.size(); ++i) {
        const Real d2 = fold.minimum_image(reference_[i], x[i]).squaredNorm();
        if (!(d2 <= limit2)) return true;  // also NaN: rebuild (the driver reports the NaN)
      }
      return false;
    }
    std::atomic<bool> moved{false};  // any of the chunks: the answer does not depend on the order
    parallel_for(
        x.size(),
        [&](std::size_t first, std::size_t last) {
          for (std::size_t i = first; i < last; ++i) {
            const Real d2 = fold.minimum_image(reference_[i], x[i]).squaredNorm();
            if (!(d2 <= limit2)) {  // also NaN: rebuild (the driver reports the NaN)
              moved.store(true, std::memory_order_relaxed);
              return;
            }
          }
        },
        particles_per_chunk);
    return moved.load(std::memory_order_relaxed);
  }

  /// Forces a rebuild at the next update or follow (e.g. after particles were moved by hand).
  void invalidate() noexcept { valid_ = false; }

  /// After a checkpoint restart of a list that followed `wider` (coupled_stepper): marks the
  /// restored pairs as taken from wider's current build, so that the next follow re-filters only
  /// after wider's next rebuild, as the uninterrupted run does.
  void mark_following(const verlet_list& wider) noexcept {
    if (valid_ && wider.valid_ && reference_ == wider.reference_) source_rebuild_ = wider.rebuilds_;
  }

  /// Checkpoint hooks: the pair list and the reference positions, so that a restarted run
  /// rebuilds exactly when the uninterrupted one would (same pairs, same summation order).
  template <class Writer>
  void save(Writer& w, const std::string& prefix) const {
    std::vector<std::uint32_t> flat;
    flat.reserve(2 * pairs_.size());
    for (const auto& p : pairs_) flat.push_back(p.i), flat.push_back(p.j);
    w.add(prefix + "pairs", flat);
    w.add(prefix + "reference", reference_);
    w.add_scalar(prefix + "valid", std::uint8_t{valid_});
    w.add_scalar(prefix + "rebuilds", static_cast<std::uint64_t>(rebuilds_));
  }
  /// Restores what save() wrote. Checked before anything changes: an even pair array, every
  /// pair i < j < the reference count, finite reference positions and, when `particles` is given,
  /// a reference count of 0 or `particles`; otherwise invalid_parameter naming the section.
  template <class Reader>
  void load(const Reader& r, const std::string& prefix,
            std::size_t particles = std::numeric_limits<std::size_t>::max()) {
    std::vector<std::uint32_t> flat;
    r.read(prefix + "pairs", flat);
    std::vector<vector> reference;
    r.read(prefix + "reference", reference);
    const auto valid = r.template scalar<std::uint8_t>(prefix + "valid");
    const auto rebuilds = r.template scalar<std::uint64_t>(prefix + "rebuilds");
    const std::size_t n = reference.size();
    require(particles == std::numeric_limits<std::size_t>::max() || n == 0 || n == particles,
            prefix + "reference (count)", n,
            "the checkpoint holds another particle count than this system's " + std::to_string(particles));
    require(flat.size() % 2 == 0, prefix + "pairs (length)", flat.size(), "must be even (i, j per pair)");
    for (std::size_t k = 0; k < flat.size(); k += 2) {
      if (!(flat[k] < flat[k + 1] && flat[k + 1] < n))
        throw_invalid(prefix + "pairs[" + std::to_string(k / 2) + "]",
                      "(" + std::to_string(flat[k]) + ", " + std::to_string(flat[k + 1]) + ")",
                      "a pair needs i < j < the " + std::to_string(n) + " reference positions");
    }
    for (std::size_t k = 0; k < n; ++k) {
      if (!reference[k].allFinite())
        throw_invalid(prefix + "reference[" + std::to_string(k) + "]", reference[k].transpose(),
                      "must be finite");
    }
    require(valid <= 1, prefix + "valid", int(valid), "must be 0 or 1");
    pairs_.clear();
    for (std::size_t k = 0; k < flat.size(); k += 2) pairs_.push_back(index_pair{flat[k], flat[k + 1]});
    reference_ = std::move(reference);
    valid_ = valid != 0;
    rebuilds_ = static_cast<std::size_t>(rebuilds);
    source_rebuild_ = own_search;
  }

  [[nodiscard]] const std::vector<index_pair>& pairs() const noexcept { return pairs_; }
  [[nodiscard]] Real cutoff() const noexcept { return cutoff_; }
  [[nodiscard]] Real skin() const noexcept { return skin_; }
  [[nodiscard]] Real range() const noexcept { return cells_.range(); }
  [[nodiscard]] std::size_t rebuilds() const noexcept { return rebuilds_; }
  [[nodiscard]] const box_type& box() const noexcept { return cells_.box(); }

 private:
  static Real checked(Real cutoff, Real skin) {
    require(cutoff > Real(0) && std::isfinite(cutoff), "verlet_list.cutoff", cutoff,
            "must be positive and finite");
    require(skin >= Real(0) && std::isfinite(skin), "verlet_list.skin", skin,
            "must be non-negative and finite");
    return cutoff + skin;
  }

  cell_list<Dim, Real> cells_;
  Real cutoff_, skin_;
  std::vector<index_pair> pairs_;
  std::vector<vector> reference_;
  std::size_t rebuilds_ = 0;
  static constexpr std::size_t own_search = std::numeric_limits<std::size_t>::max();
  std::size_t source_rebuild_ = own_search;  ///< follow(): the wider list's rebuild it was filtered from
  bool valid_ = false;
};

}  // namespace mrfluid
