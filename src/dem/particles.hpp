#pragma once
// Spheres as a structure of arrays in kernel memory. Each particle keeps a
// stable id across the re-sorting done by the neighbour search.
#include <cstdint>
#include <vector>

#include "core/device_array.hpp"
#include "core/vec3.hpp"

namespace winnow {

// Raw pointers handed to kernels.
struct ParticleView {
  Vec3* pos;
  Vec3* vel;
  Vec3* omega;
  Vec3* force;
  Vec3* torque;
  // Hooks for external (e.g. fluid) forces and torques, summed each step;
  // null where the particles hold none (Particles::hold_external_force).
  Vec3* ext_force;
  Vec3* ext_torque;
  double* radius;
  double* mass;
  int* material;
  std::int64_t* id;
  std::size_t n;
};

// Host copy of the particle state (input, output, tests). ext_force and
// ext_torque are either empty (zero for every particle) or one per particle.
struct HostParticles {
  std::vector<Vec3> pos, vel, omega, force, torque, ext_force, ext_torque;
  std::vector<double> radius, mass;
  std::vector<int> material;
  std::vector<std::int64_t> id;

  std::size_t size() const { return pos.size(); }
  // Appends one sphere at rest-state defaults (no force, no spin; an
  // external force or torque held for the others is zero for it).
  void add(Vec3 x, Vec3 v, double r, double density, int material_index, std::int64_t particle_id);
  void append(const HostParticles& other);
  // Returns the index of each id (ids need not be dense).
  std::vector<std::size_t> index_by_id() const;
};

// The index of each id in `ids` (size max id + 1; std::size_t(-1) for an id
// not present): ids need not be dense.
std::vector<std::size_t> index_by_id(const std::vector<std::int64_t>& ids);

// Per-particle arrays owned elsewhere (a coupling's host cells and their
// margins) that must follow the particles through every re-sort, removal
// and insertion. A copy of a Particles does not carry them (its owner did
// not attach to it).
struct AttachedArrays {
  std::vector<DeviceArray<int>*> ints;
  std::vector<DeviceArray<double>*> doubles;
  std::vector<DeviceArray<Vec3>*> vectors;
  AttachedArrays() = default;
  AttachedArrays(const AttachedArrays&) {}
  AttachedArrays& operator=(const AttachedArrays&) { return *this; }
};

class Particles {
 public:
  void upload(const HostParticles& h);
  HostParticles download() const;
  std::size_t size() const { return pos.size(); }
  ParticleView view();

  // Reorders every per-particle array: new[k] = old[order[k]].
  void permute(const DeviceArray<int>& order);
  // Keeps the first n particles.
  void truncate(std::size_t n);
  // The external force and torque arrays are held only once something
  // writes them (the coupling's fluid force, a test's hook): 48 bytes a
  // sphere a DEM-only run does not need (issue 15's memory budget). These
  // hold the array, zero, if it is not held yet; appended particles get zero.
  void hold_external_force();
  void hold_external_torque();
  // Adds particles at the end.
  void append(const HostParticles& h);
  // Keeps `a` (same length as the particles, or empty) in step with the
  // particles: permuted, truncated and extended as they are (appended
  // particles get -1 in an int array, zero in the others). The caller
  // detaches it before it goes away.
  void attach(DeviceArray<int>* a);
  void attach(DeviceArray<double>* a);
  void attach(DeviceArray<Vec3>* a);
  void detach(DeviceArray<int>* a);
  void detach(DeviceArray<double>* a);
  void detach(DeviceArray<Vec3>* a);

  DeviceArray<Vec3> pos, vel, omega, force, torque;
  DeviceArray<Vec3> ext_force, ext_torque;  // empty (zero) or one per particle
  DeviceArray<double> radius, mass;
  DeviceArray<int> material;
  DeviceArray<std::int64_t> id;

 private:
  AttachedArrays attached_;
};

}  // namespace winnow
