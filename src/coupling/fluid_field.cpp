#include "coupling/fluid_field.hpp"

#include <fmt/format.h>
#include <cmath>
#include <stdexcept>

namespace winnow {

namespace {

bool finite(Vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

}  // namespace

void check_fluid_mesh(const FluidMesh& mesh) {
  if (mesh.centres.empty()) throw std::invalid_argument("the fluid mesh has no cells");
  if (mesh.volumes.size() != mesh.centres.size())
    throw std::invalid_argument(fmt::format("the fluid mesh has {} centres but {} volumes", mesh.centres.size(),
                                            mesh.volumes.size()));
  for (std::size_t c = 0; c < mesh.size(); ++c) {
    if (!finite(mesh.centres[c])) throw std::invalid_argument(fmt::format("fluid cell {}: centre is not finite", c));
    if (!(mesh.volumes[c] > 0.0) || !std::isfinite(mesh.volumes[c]))
      throw std::invalid_argument(fmt::format("fluid cell {}: volume {} is not a positive number", c, mesh.volumes[c]));
  }
}

void check_fluid_state(const FluidState& s, std::size_t cells) {
  if (s.velocity.size() != cells || s.velocity_gradient.size() != cells || s.pressure_gradient.size() != cells)
    throw std::invalid_argument(fmt::format("fluid fields for {} / {} / {} cells (velocity, gradient, pressure "
                                            "gradient), but the mesh has {}",
                                            s.velocity.size(), s.velocity_gradient.size(), s.pressure_gradient.size(),
                                            cells));
  // Finite too: an infinite density or viscosity passes "> 0" and turns
  // every drag force, then every particle, into NaN.
  if (!(s.density > 0.0) || !std::isfinite(s.density))
    throw std::invalid_argument(fmt::format("the fluid density {} must be a positive, finite number (kg/m^3)", s.density));
  if (!(s.viscosity > 0.0) || !std::isfinite(s.viscosity))
    throw std::invalid_argument(fmt::format("the fluid viscosity {} must be a positive, finite number (Pa s)",
                                            s.viscosity));
  for (std::size_t c = 0; c < cells; ++c) {
    bool ok = finite(s.velocity[c]) && finite(s.pressure_gradient[c]);
    for (double g : s.velocity_gradient[c].m) ok = ok && std::isfinite(g);
    if (!ok) throw std::invalid_argument(fmt::format("fluid cell {}: a field value is not finite", c));
  }
}

}  // namespace winnow
