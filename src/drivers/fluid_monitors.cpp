#include "drivers/fluid_monitors.hpp"

#include "formats/csv_rows.hpp"
#include "winnow/client.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <stdexcept>

namespace winnow {

namespace {

// Mean of `field` over the cell layer k (area-weighted).
double layer_mean(const cfd::Grid& g, const std::vector<double>& field, int k) {
  double sum = 0.0, area = 0.0;
  for (int j = 0; j < g.ny(); ++j)
    for (int i = 0; i < g.nx(); ++i) {
      const double a = (g.x[std::size_t(i) + 1] - g.x[std::size_t(i)]) * (g.y[std::size_t(j) + 1] - g.y[std::size_t(j)]);
      sum += a * field[g.index(i, j, k)];
      area += a;
    }
  return sum / area;
}

// The height where the cumulative solid volume over the layers reaches
// `fraction` of the total, interpolated linearly within the layer.
double solid_height(const cfd::Grid& g, const std::vector<double>& layer_solid, double total, double fraction) {
  if (total <= 0.0) return 0.0;
  double below = 0.0;
  for (int k = 0; k < g.nz(); ++k) {
    const double in = layer_solid[std::size_t(k)];
    if (below + in >= fraction * total) {
      const double f = in > 0.0 ? (fraction * total - below) / in : 0.0;
      return g.z[std::size_t(k)] + f * (g.z[std::size_t(k) + 1] - g.z[std::size_t(k)]) - g.z.front();
    }
    below += in;
  }
  return g.z.back() - g.z.front();
}

}  // namespace

Monitors measure_monitors(double time, const cfd::Grid& g, const std::vector<double>& pressure,
                          const std::vector<double>& eps, const double* dem, double gas_density, double gravity_z) {
  Monitors m;
  m.time = time;
  // The pressures at the bottom and top faces, extrapolated linearly from
  // the two cell layers next to each (a bed resting on the bottom has solids
  // below the first cell centre: stopping there would miss their weight).
  const int n = g.nz();
  const auto face_pressure = [&](int k0, int k1, double z_face) {
    const double p0 = layer_mean(g, pressure, k0), p1 = layer_mean(g, pressure, k1);
    const double z0 = g.centre(0, 0, k0).z, z1 = g.centre(0, 0, k1).z;
    return p0 + (p1 - p0) * (z_face - z0) / (z1 - z0);
  };
  const double p_bottom = n > 1 ? face_pressure(0, 1, g.z.front()) : layer_mean(g, pressure, 0);
  const double p_top = n > 1 ? face_pressure(n - 1, n - 2, g.z.back()) : layer_mean(g, pressure, 0);
  const double head = gas_density * std::fabs(gravity_z) * (g.z.back() - g.z.front());
  m.bed_pressure_drop = p_bottom - p_top - head;
  std::vector<double> layer_solid(std::size_t(g.nz()), 0.0);
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const double solid = (1.0 - eps[g.index(i, j, k)]) * g.volume(i, j, k);
        layer_solid[std::size_t(k)] += solid;
        m.solid_volume += solid;
      }
  m.particles = dem[WINNOW_SUMMARY_PARTICLES];
  m.particle_kinetic_energy = dem[WINNOW_SUMMARY_KINETIC_ENERGY];
  m.mean_particle_velocity = {dem[WINNOW_SUMMARY_VELOCITY_X], dem[WINNOW_SUMMARY_VELOCITY_X + 1],
                              dem[WINNOW_SUMMARY_VELOCITY_X + 2]};
  m.bed_height = solid_height(g, layer_solid, m.solid_volume, 0.95);
  return m;
}

MonitorLog::MonitorLog(const std::string& path, double resume_time) {
  const bool append = resume_time > 0.0 && std::filesystem::exists(path);
  if (append) drop_csv_rows_after(path, resume_time);
  f_ = std::fopen(path.c_str(), append ? "a" : "w");
  if (!f_) throw std::runtime_error(fmt::format("cannot write {}: {}", path, std::strerror(errno)));
  if (append) return;
  std::fprintf(f_, "time_s,bed_pressure_drop_Pa,bed_height_m,mean_particle_velocity_x_m_s,"
                   "mean_particle_velocity_y_m_s,mean_particle_velocity_z_m_s,particle_kinetic_energy_J,"
                   "particles,solid_volume_m3\n");
}

MonitorLog::~MonitorLog() {
  if (f_) std::fclose(f_);
}

void MonitorLog::row(const Monitors& m) {
  std::fprintf(f_, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.0f,%.9g\n", m.time, m.bed_pressure_drop, m.bed_height,
               m.mean_particle_velocity.x, m.mean_particle_velocity.y, m.mean_particle_velocity.z,
               m.particle_kinetic_energy, m.particles, m.solid_volume);
  std::fflush(f_);
}

}  // namespace winnow
