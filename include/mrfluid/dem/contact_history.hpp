// The springs of the frictional contacts (concepts/contact_law.hpp's contact_spring), kept from
// one force evaluation to the next.
//
// Pair contacts are keyed by their particle pair (i < j, so the key does not depend on the list
// order or on periodic wraps: the displacement is recomputed by minimum image). A pass walks the
// contact pair list in order; what it finds touching is recorded in that order with its slot (its
// position in the list). The next pass over the same list (no rebuild since: the list's build
// count is unchanged) finds each old spring by a cursor that moves with the slots, O(pairs);
// after a rebuild the old records are sorted by key once and searched, O(contacts log contacts).
// Either way the same springs are found, so results do not depend on when the list was rebuilt.
// A contact that opens loses its spring; one that closes starts from zero.
//
// Wall contacts are dense: one spring per wall and particle, zeroed while they do not touch.
//
// No allocation in a pass once the largest contact count so far has been reached.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "mrfluid/concepts/contact_law.hpp"
#include "mrfluid/core/errors.hpp"
#include "mrfluid/core/parallel.hpp"

namespace mrfluid {

/// What a system with a normal-only contact law holds instead of a contact_history.
struct no_contact_history {};

template <int Dim, class Real = double>
class contact_history {
 public:
  using spring = contact_spring<Dim, Real>;
  using vector = typename spring::vector;
  using angular_vector = typename spring::angular_vector;

  struct record {
    std::uint64_t key;   ///< (i << 32) | j
    std::uint32_t slot;  ///< position of the pair in the list it was found in
    spring value;
  };

  [[nodiscard]] static constexpr std::uint64_t key(std::uint32_t i, std::uint32_t j) noexcept {
    return (std::uint64_t{i} << 32) | std::uint64_t{j};
  }

  // ---- one pass over a pair list ------------------------------------------------------------------
  /// Opens a pass over a pair list built `list_build` times (verlet_list::rebuilds()).
  void begin_pass(std::size_t list_build) {
    search_ = list_build != list_build_;
    if (search_) {
      std::sort(previous_.begin(), previous_.end(),
                [](const record& a, const record& b) { return a.key < b.key; });
    }
    list_build_ = list_build;
    current_.clear();
  }
  /// The spring the pair at `slot` (key k) had at the last pass into `out`; false (and `out`
  /// zero) for a contact that was not touching then. `cursor` is the caller's (one per chunk of
  /// the list on threads): it starts at cursor_at(the first slot), and slots come in increasing
  /// order.
  [[nodiscard]] bool find(std::size_t& cursor, std::uint32_t slot, std::uint64_t k,
                          spring& out) const noexcept {
    if (!search_) {
      while (cursor < previous_.size() && previous_[cursor].slot < slot) ++cursor;
      if (cursor < previous_.size() && previous_[cursor].slot == slot)
        return out = previous_[cursor].value, true;
      return out = spring{}, false;
    }
    const auto it = std::lower_bound(previous_.begin(), previous_.end(), k,
                                     [](const record& a, std::uint64_t b) { return a.key < b; });
    if (it != previous_.end() && it->key == k) return out = it->value, true;
    return out = spring{}, false;
  }
  /// Where a cursor for the slots from `slot` on starts (the last pass's records are in slot order
  /// when the list was not rebuilt; after a rebuild find searches by key and ignores the cursor).
  [[nodiscard]] std::size_t cursor_at(std::uint32_t slot) const noexcept {
    if (search_) return 0;
    return static_cast<std::size_t>(
        std::lower_bound(previous_.begin(), previous_.end(), slot,
                         [](const record& a, std::uint32_t b) { return a.slot < b; }) -
        previous_.begin());
  }
  /// The records of a pass split over chunks of the list on threads: prepare, each chunk
  /// start(c)s its own and appends its touching pairs in list order, then keep_chunks().
  [[nodiscard]] chunk_lists<record>& chunk_records() noexcept { return chunk_current_; }
  /// Appends the chunks' records, in chunk order (= list order), to this pass's.
  void keep_chunks() { chunk_current_.append_to(current_); }
  /// This pass's records so far: a serial pass appends the touching pairs' updated springs
  /// (key, slot, spring) to them directly, in list order.
  [[nodiscard]] std::vector<record>& records() noexcept { return current_; }
  /// Closes the pass: its records become the ones the next pass finds; slip work accumulated.
  void end_pass(Real slip_work) {
    std::swap(previous_, current_);
    slip_work_ += slip_work;
  }

  // ---- walls ----------------------------------------------------------------------------------------
  /// Sizes the wall springs for `walls` walls and `particles` particles (zeroed when it changes).
  void prepare_walls(std::size_t walls, std::size_t particles) {
    if (wall_springs_.size() != walls * particles) {
      wall_springs_.assign(walls * particles, spring{});
      wall_touching_.assign(walls * particles, 0);
    }
    particles_ = particles;
  }
  [[nodiscard]] spring& wall_spring(std::size_t wall, std::size_t particle) noexcept {
    return wall_springs_[wall * particles_ + particle];
  }
  /// Whether the particle touched the wall at the last pass (set by the wall loop).
  [[nodiscard]] std::uint8_t& wall_touching(std::size_t wall, std::size_t particle) noexcept {
    return wall_touching_[wall * particles_ + particle];
  }
  void add_slip_work(Real w) noexcept { slip_work_ += w; }

  // ---- what it holds ------------------------------------------------------------------------------
  /// The pair contacts of the last pass (key, slot, spring), in list order.
  [[nodiscard]] const std::vector<record>& pair_contacts() const noexcept { return previous_; }
  [[nodiscard]] const std::vector<spring>& wall_springs() const noexcept { return wall_springs_; }
  /// Energy dissipated by the Coulomb and rolling limits since the start [J].
  [[nodiscard]] Real slip_work() const noexcept { return slip_work_; }

  /// Forgets every spring (the contacts start afresh).
  void clear() noexcept {
    previous_.clear(), current_.clear();
    for (auto& s : wall_springs_) s = spring{};
    for (auto& t : wall_touching_) t = 0;
    list_build_ = no_build;
  }

  /// Checkpoint hooks: every spring and the slip work (a restart continues bit for bit).
  template <class Writer>
  void save(Writer& w, const std::string& prefix) const {
    std::vector<std::uint64_t> keys;
    std::vector<std::uint32_t> slots;
    std::vector<vector> tangential, wall_tangential;
    std::vector<angular_vector> rolling, wall_rolling;
    for (const auto& r : previous_) {
      keys.push_back(r.key), slots.push_back(r.slot);
      tangential.push_back(r.value.tangential), rolling.push_back(r.value.rolling);
    }
    for (const auto& s : wall_springs_)
      wall_tangential.push_back(s.tangential), wall_rolling.push_back(s.rolling);
    w.add(prefix + "keys", keys), w.add(prefix + "slots", slots);
    w.add(prefix + "tangential", tangential), w.add(prefix + "rolling", rolling);
    w.add(prefix + "wall_tangential", wall_tangential), w.add(prefix + "wall_rolling", wall_rolling);
    w.add(prefix + "wall_touching", wall_touching_);
    w.add_scalar(prefix + "wall_particles", static_cast<std::uint64_t>(particles_));
    w.add_scalar(prefix + "slip_work", static_cast<double>(slip_work_));
  }
  /// Restores what save() wrote (checked: equal array lengths, keys i < j < `particles`, finite
  /// springs); the next pass searches by key, so the list need not match the saved slots.
  template <class Reader>
  void load(const Reader& r, const std::string& prefix, std::size_t particles) {
    std::vector<std::uint64_t> keys;
    std::vector<std::uint32_t> slots;
    std::vector<vector> tangential, wall_tangential;
    std::vector<angular_vector> rolling, wall_rolling;
    r.read(prefix + "keys", keys), r.read(prefix + "slots", slots);
    r.read(prefix + "tangential", tangential), r.read(prefix + "rolling", rolling);
    r.read(prefix + "wall_tangential", wall_tangential), r.read(prefix + "wall_rolling", wall_rolling);
    std::vector<std::uint8_t> touching;
    r.read(prefix + "wall_touching", touching);
    const auto wall_particles =
        static_cast<std::size_t>(r.template scalar<std::uint64_t>(prefix + "wall_particles"));
    const double slip = r.template scalar<double>(prefix + "slip_work");
    require(slots.size() == keys.size() && tangential.size() == keys.size() && rolling.size() == keys.size(),
            prefix + "(pair arrays)", keys.size(), "keys, slots and springs must have one length");
    require(wall_rolling.size() == wall_tangential.size() && touching.size() == wall_tangential.size(),
            prefix + "wall_rolling (count)", wall_rolling.size(),
            "wall_rolling and wall_touching must have wall_tangential's length " +
                std::to_string(wall_tangential.size()));
    require(wall_particles == 0 || wall_particles == particles, prefix + "wall_particles", wall_particles,
            "must be 0 or the particle count " + std::to_string(particles));
    std::vector<record> restored;
    restored.reserve(keys.size());
    for (std::size_t k = 0; k < keys.size(); ++k) {
      const auto i = keys[k] >> 32, j = keys[k] & 0xffffffffu;
      require(i < j && j < particles, prefix + "keys[" + std::to_string(k) + "]", keys[k],
              "must encode a pair i < j < " + std::to_string(particles));
      require(finite(tangential[k]) && finite(rolling[k]), prefix + "tangential[" + std::to_string(k) + "]",
              tangential[k].transpose(), "must be finite");
      restored.push_back({keys[k], slots[k], spring{tangential[k], rolling[k]}});
    }
    std::vector<spring> walls;
    walls.reserve(wall_tangential.size());
    for (std::size_t k = 0; k < wall_tangential.size(); ++k) {
      require(finite(wall_tangential[k]) && finite(wall_rolling[k]),
              prefix + "wall_tangential[" + std::to_string(k) + "]", wall_tangential[k].transpose(),
              "must be finite");
      walls.push_back(spring{wall_tangential[k], wall_rolling[k]});
    }
    require(std::isfinite(slip) && slip >= 0, prefix + "slip_work", slip, "must be non-negative and finite");
    previous_ = std::move(restored), current_.clear();
    wall_springs_ = std::move(walls), wall_touching_ = std::move(touching), particles_ = wall_particles;
    slip_work_ = static_cast<Real>(slip);
    list_build_ = no_build;  // search by key at the next pass
  }

 private:
  static constexpr std::size_t no_build = std::numeric_limits<std::size_t>::max();
  template <class T>
  static bool finite(const T& v) {
    if constexpr (std::is_floating_point_v<T>) {
      return std::isfinite(v);
    } else {
      return v.allFinite();
    }
  }

  std::vector<record> previous_, current_;
  chunk_lists<record> chunk_current_;
  std::vector<spring> wall_springs_;
  std::vector<std::uint8_t> wall_touching_;
  std::size_t particles_ = 0;
  std::size_t list_build_ = no_build;
  bool search_ = true;
  Real slip_work_ = 0;
};

}  // namespace mrfluid
