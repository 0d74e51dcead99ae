#include "dem/particles.hpp"

#include <algorithm>

#include "core/permute.hpp"

namespace winnow {

namespace {

// An optional per-particle array (empty: zero for all) of n_a entries
// grown by b's n_b: stays empty while both are; otherwise zero-filled
// where either side held none.
void append_optional(std::vector<Vec3>& a, std::size_t n_a, const std::vector<Vec3>& b, std::size_t n_b) {
  if (a.empty() && b.empty()) return;
  a.resize(n_a);
  if (b.empty())
    a.resize(n_a + n_b);
  else
    a.insert(a.end(), b.begin(), b.end());
}

void append_optional(DeviceArray<Vec3>& a, std::size_t n_a, const std::vector<Vec3>& b, std::size_t n_b) {
  if (a.empty() && b.empty()) return;
  if (a.empty()) {
    a.resize(n_a);
    a.fill_zero();
  }
  a.append(b.empty() ? std::vector<Vec3>(n_b) : b);
}

void assign_optional(DeviceArray<Vec3>& a, const std::vector<Vec3>& host) {
  if (host.empty())
    a.release();
  else
    a.assign(host);
}

void hold_zero(DeviceArray<Vec3>& a, std::size_t n) {
  if (!a.empty() || n == 0) return;
  a.resize(n);
  a.fill_zero();
}

}  // namespace

void HostParticles::add(Vec3 x, Vec3 v, double r, double density, int material_index, std::int64_t particle_id) {
  const double pi = 3.14159265358979323846;
  pos.push_back(x);
  vel.push_back(v);
  omega.push_back({});
  force.push_back({});
  torque.push_back({});
  if (!ext_force.empty()) ext_force.push_back({});
  if (!ext_torque.empty()) ext_torque.push_back({});
  radius.push_back(r);
  mass.push_back(density * 4.0 / 3.0 * pi * r * r * r);
  material.push_back(material_index);
  id.push_back(particle_id);
}

void HostParticles::append(const HostParticles& o) {
  append_optional(ext_force, size(), o.ext_force, o.size());
  append_optional(ext_torque, size(), o.ext_torque, o.size());
  pos.insert(pos.end(), o.pos.begin(), o.pos.end());
  vel.insert(vel.end(), o.vel.begin(), o.vel.end());
  omega.insert(omega.end(), o.omega.begin(), o.omega.end());
  force.insert(force.end(), o.force.begin(), o.force.end());
  torque.insert(torque.end(), o.torque.begin(), o.torque.end());
  radius.insert(radius.end(), o.radius.begin(), o.radius.end());
  mass.insert(mass.end(), o.mass.begin(), o.mass.end());
  material.insert(material.end(), o.material.begin(), o.material.end());
  id.insert(id.end(), o.id.begin(), o.id.end());
}

std::vector<std::size_t> index_by_id(const std::vector<std::int64_t>& ids) {
  std::int64_t max_id = -1;
  for (std::int64_t i : ids) max_id = i > max_id ? i : max_id;
  std::vector<std::size_t> index(std::size_t(max_id + 1), std::size_t(-1));
  for (std::size_t k = 0; k < ids.size(); ++k) index[std::size_t(ids[k])] = k;
  return index;
}

std::vector<std::size_t> HostParticles::index_by_id() const { return winnow::index_by_id(id); }

void Particles::upload(const HostParticles& h) {
  pos.assign(h.pos);
  vel.assign(h.vel);
  omega.assign(h.omega);
  force.assign(h.force);
  torque.assign(h.torque);
  assign_optional(ext_force, h.ext_force);
  assign_optional(ext_torque, h.ext_torque);
  radius.assign(h.radius);
  mass.assign(h.mass);
  material.assign(h.material);
  id.assign(h.id);
}

HostParticles Particles::download() const {
  HostParticles h;
  pos.copy_to_host(h.pos);
  vel.copy_to_host(h.vel);
  omega.copy_to_host(h.omega);
  force.copy_to_host(h.force);
  torque.copy_to_host(h.torque);
  ext_force.copy_to_host(h.ext_force);
  ext_torque.copy_to_host(h.ext_torque);
  radius.copy_to_host(h.radius);
  mass.copy_to_host(h.mass);
  material.copy_to_host(h.material);
  id.copy_to_host(h.id);
  return h;
}

ParticleView Particles::view() {
  Vec3* ef = ext_force.empty() ? nullptr : ext_force.data();
  Vec3* et = ext_torque.empty() ? nullptr : ext_torque.data();
  return {pos.data(), vel.data(),  omega.data(),    force.data(), torque.data(), ef,
          et,         radius.data(), mass.data(), material.data(), id.data(),   pos.size()};
}

void Particles::append(const HostParticles& h) {
  append_optional(ext_force, size(), h.ext_force, h.size());
  append_optional(ext_torque, size(), h.ext_torque, h.size());
  pos.append(h.pos);
  vel.append(h.vel);
  omega.append(h.omega);
  force.append(h.force);
  torque.append(h.torque);
  radius.append(h.radius);
  mass.append(h.mass);
  material.append(h.material);
  id.append(h.id);
  for (DeviceArray<int>* a : attached_.ints)
    if (!a->empty()) a->append(std::vector<int>(h.size(), -1));
  for (DeviceArray<double>* a : attached_.doubles)
    if (!a->empty()) a->append(std::vector<double>(h.size(), 0.0));
  for (DeviceArray<Vec3>* a : attached_.vectors)
    if (!a->empty()) a->append(std::vector<Vec3>(h.size(), Vec3{0, 0, 0}));
}

void Particles::hold_external_force() { hold_zero(ext_force, size()); }
void Particles::hold_external_torque() { hold_zero(ext_torque, size()); }

namespace {

template <class T>
void attach_to(std::vector<DeviceArray<T>*>& list, DeviceArray<T>* a) {
  if (std::find(list.begin(), list.end(), a) == list.end()) list.push_back(a);
}

template <class T>
void detach_from(std::vector<DeviceArray<T>*>& list, DeviceArray<T>* a) {
  list.erase(std::remove(list.begin(), list.end(), a), list.end());
}

template <class T>
void truncate_attached(const std::vector<DeviceArray<T>*>& list, std::size_t n) {
  for (DeviceArray<T>* a : list)
    if (!a->empty()) a->resize(n);
}

template <class T>
void permute_attached(const std::vector<DeviceArray<T>*>& list, const int* order, std::size_t n) {
  for (DeviceArray<T>* a : list)
    if (a->size() == n) permute_in_place(*a, order);
}

}  // namespace

void Particles::attach(DeviceArray<int>* a) { attach_to(attached_.ints, a); }
void Particles::attach(DeviceArray<double>* a) { attach_to(attached_.doubles, a); }
void Particles::attach(DeviceArray<Vec3>* a) { attach_to(attached_.vectors, a); }
void Particles::detach(DeviceArray<int>* a) { detach_from(attached_.ints, a); }
void Particles::detach(DeviceArray<double>* a) { detach_from(attached_.doubles, a); }
void Particles::detach(DeviceArray<Vec3>* a) { detach_from(attached_.vectors, a); }

void Particles::truncate(std::size_t n) {
  for (DeviceArray<Vec3>* a : {&pos, &vel, &omega, &force, &torque}) a->resize(n);
  for (DeviceArray<Vec3>* a : {&ext_force, &ext_torque})
    if (!a->empty()) a->resize(n);
  radius.resize(n);
  mass.resize(n);
  material.resize(n);
  id.resize(n);
  truncate_attached(attached_.ints, n);
  truncate_attached(attached_.doubles, n);
  truncate_attached(attached_.vectors, n);
}

void Particles::permute(const DeviceArray<int>& order) {
  const int* o = order.data();
  DeviceArray<Vec3> v3;
  for (DeviceArray<Vec3>* a : {&pos, &vel, &omega, &force, &torque, &ext_force, &ext_torque})
    if (!a->empty()) permute_in_place(*a, o, v3);  // an empty one would take v3's memory
  DeviceArray<double> s;
  permute_in_place(radius, o, s);
  permute_in_place(mass, o, s);
  permute_in_place(material, o);
  permute_in_place(id, o);
  const std::size_t n = pos.size();
  permute_attached(attached_.ints, o, n);
  permute_attached(attached_.doubles, o, n);
  permute_attached(attached_.vectors, o, n);
}

}  // namespace winnow
