#pragma once
// Per-particle state of particle-wall contacts: the springs of each
// (wall, particle) contact and a bit mask of the walls a particle touched
// last step, so walls it is far from cost no memory traffic.
#include <cstdint>

#include "core/device_array.hpp"
#include "dem/contact_law.hpp"
#include "dem/dem_state.hpp"

namespace winnow {

struct WallContactsView {
  ContactHistory* history;  // [wall * n + particle]
  std::uint64_t* active;    // bit w set: wall w (w < 64) touched the particle last step
  int n_walls;
};

class WallContacts {
 public:
  void reset(std::size_t n_particles, int n_walls);
  // Follows a re-sort of the particles, new[k] = old[order[k]], keeping the
  // first n_keep of them.
  void permute(const DeviceArray<int>& order, std::size_t n_keep);
  // Makes room for particles appended at the end (no wall contact yet).
  void grow(std::size_t n_particles);
  WallContactsView view() { return {history.data(), active.data(), n_walls_}; }
  WallContactsState save() const { return {n_walls_, history.to_host(), active.to_host()}; }
  // Throws std::invalid_argument if the state does not fit n_particles.
  void restore(const WallContactsState& s, std::size_t n_particles);
  int n_walls() const { return n_walls_; }

 private:
  int n_walls_ = 0;
  std::size_t n_ = 0;
  DeviceArray<ContactHistory> history;
  DeviceArray<std::uint64_t> active;
};

}  // namespace winnow
