#include "dem/particles.hpp"

#include <algorithm>

#include "core/permute.hpp"

namespace winnow {

void HostParticles::add(Vec3 x, Vec3 v, double r, double density, int material_index, std::int64_t particle_id) {
  const double pi = 3.14159265358979323846;
  pos.push_back(x);
  vel.push_back(v);
  omega.push_back({});
  force.push_back({});
  torque.push_back({});
  ext_force.push_back({});
  ext_torque.push_back({});
  radius.push_back(r);
  mass.push_back(density * 4.0 / 3.0 * pi * r * r * r);
  material.push_back(material_index);
  id.push_back(particle_id);
}

void HostParticles::append(const HostParticles& o) {
  pos.insert(pos.end(), o.pos.begin(), o.pos.end());
  vel.insert(vel.end(), o.vel.begin(), o.vel.end());
  omega.insert(omega.end(), o.omega.begin(), o.omega.end());
  force.insert(force.end(), o.force.begin(), o.force.end());
  torque.insert(torque.end(), o.torque.begin(), o.torque.end());
  ext_force.insert(ext_force.end(), o.ext_force.begin(), o.ext_force.end());
  ext_torque.insert(ext_torque.end(), o.ext_torque.begin(), o.ext_torque.end());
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
  ext_force.assign(h.ext_force);
  ext_torque.assign(h.ext_torque);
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
  return {pos.data(),       vel.data(),        omega.data(),  force.data(),    torque.data(), ext_force.data(),
          ext_torque.data(), radius.data(),    mass.data(),   material.data(), id.data(),     pos.size()};
}

void Particles::append(const HostParticles& h) {
  pos.append(h.pos);
  vel.append(h.vel);
  omega.append(h.omega);
  force.append(h.force);
  torque.append(h.torque);
  ext_force.append(h.ext_force);
  ext_torque.append(h.ext_torque);
  radius.append(h.radius);
  mass.append(h.mass);
  material.append(h.material);
  id.append(h.id);
  for (DeviceArray<int>* a : attached_.list)
    if (!a->empty()) a->append(std::vector<int>(h.size(), -1));
}

void Particles::attach(DeviceArray<int>* a) {
  if (std::find(attached_.list.begin(), attached_.list.end(), a) == attached_.list.end()) attached_.list.push_back(a);
}

void Particles::detach(DeviceArray<int>* a) {
  attached_.list.erase(std::remove(attached_.list.begin(), attached_.list.end(), a), attached_.list.end());
}

void Particles::truncate(std::size_t n) {
  for (DeviceArray<Vec3>* a : {&pos, &vel, &omega, &force, &torque, &ext_force, &ext_torque}) a->resize(n);
  radius.resize(n);
  mass.resize(n);
  material.resize(n);
  id.resize(n);
  for (DeviceArray<int>* a : attached_.list)
    if (!a->empty()) a->resize(n);
}

void Particles::permute(const DeviceArray<int>& order) {
  const int* o = order.data();
  DeviceArray<Vec3> v3;
  for (DeviceArray<Vec3>* a : {&pos, &vel, &omega, &force, &torque, &ext_force, &ext_torque}) permute_in_place(*a, o, v3);
  DeviceArray<double> s;
  permute_in_place(radius, o, s);
  permute_in_place(mass, o, s);
  permute_in_place(material, o);
  permute_in_place(id, o);
  const std::size_t n = pos.size();
  for (DeviceArray<int>* a : attached_.list)
    if (a->size() == n) permute_in_place(*a, o);
}

}  // namespace winnow
