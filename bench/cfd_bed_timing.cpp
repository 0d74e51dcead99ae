// Built-in CFD solver benchmark: one step on the 44 x 10 x 120 grid of a
// pseudo-2D fluidized bed (docs/cfd.md "Performance"): air, inlet at the
// bottom at 0.3 m/s, outlet at the top, a bed of eps 0.4..0.6 in the lower
// half with Gidaspow/Ergun beta, a moving void-fraction pattern so every
// step solves a fresh pressure problem; the mean of 20 steps after 2
// start-up steps. Prints one JSON line.
//
//   OMP_NUM_THREADS=2 build/bench/cfd_bed_timing [--jacobi]
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "cfd/flow_solver.hpp"
#include "coupling/drag_law.hpp"

using namespace winnow;
using namespace winnow::cfd;

namespace {

void time_bed(bool multigrid) {
  const Grid grid = Grid::uniform({0, 0, 0}, {0.044, 0.01, 0.12}, 44, 10, 120);
  Boundaries bc;
  for (Boundary& b : bc) b.kind = BoundaryKind::no_slip;
  bc[4].kind = BoundaryKind::velocity_inlet;
  bc[4].velocity = {0, 0, 0.3};
  bc[5].kind = BoundaryKind::pressure_outlet;
  FluidProperties fluid;  // air
  SolverSettings settings;
  settings.time_step = 1e-4;
  settings.multigrid = multigrid;
  FlowSolver s(grid, bc, fluid, settings);
  const std::size_t n = grid.cells();
  std::vector<double> eps(n), beta(n);
  std::vector<Vec3> src(n), ustar(n);
  DragLaw law;
  double total = 0.0;
  int pit = 0, mit = 0;
  const int steps = 20;
  for (int step = 0; step < steps + 2; ++step) {
    const std::vector<Vec3> u = s.cell_velocity();
    for (int k = 0; k < grid.nz(); ++k)
      for (int j = 0; j < grid.ny(); ++j)
        for (int i = 0; i < grid.nx(); ++i) {
          const std::size_t c = grid.index(i, j, k);
          const Vec3 x = grid.centre(i, j, k);
          const double e = x.z < 0.06 ? 0.5 + 0.1 * std::sin(300 * x.x + 40 * x.z + 0.5 * step) : 1.0;
          eps[c] = e;
          beta[c] = e < 1.0 ? gidaspow_beta(law, e, 5e-4, fluid.density, fluid.viscosity, norm(u[c])) : 0.0;
          ustar[c] = u[c];
          src[c] = -beta[c] * u[c];
        }
    s.set_void_fraction(eps);
    s.set_particle_momentum(src, beta, ustar);
    const StepStats st = s.step();
    if (step >= 2) {  // the first steps start the flow
      total += st.seconds;
      pit += st.pressure_iterations;
      mit += st.momentum_iterations;
    }
  }
  std::printf("{\"benchmark\":\"cfd_bed_timing\",\"cells\":%zu,\"pressure_solver\":\"%s\",\"threads\":%d,"
              "\"steps\":%d,\"ms_per_step\":%.4g,\"ns_per_cell_step\":%.4g,\"pressure_iterations_per_step\":%.3g,"
              "\"momentum_iterations_per_step\":%.3g}\n",
              n, multigrid ? "multigrid-CG" : "Jacobi-CG", omp_get_max_threads(), steps, 1e3 * total / steps,
              1e9 * total / steps / n, double(pit) / steps, double(mit) / steps);
}

}  // namespace

int main(int argc, char** argv) {
  const bool jacobi = argc > 1 && std::strcmp(argv[1], "--jacobi") == 0;
  if (argc > 2 || (argc == 2 && !jacobi)) {
    std::fprintf(stderr, "usage: cfd_bed_timing [--jacobi]  (default: the multigrid-preconditioned pressure CG)\n");
    return 2;
  }
  time_bed(!jacobi);
  return 0;
}
