/*
 * A worked example of the Winnow C client library (include/winnow/client.h):
 * a tiny "CFD code" whose flow is prescribed, not solved — air rising
 * uniformly through a box — coupled to the Winnow DEM server, which holds a
 * bed of particles in that box (case.toml beside this file).
 *
 *   build/apps/winnow dem serve examples/prescribed_flow/case.toml --address-file /tmp/winnow.addr &
 *   build/examples/prescribed_flow "$(cat /tmp/winnow.addr)" --steps 100
 *
 * Each step it sends the cells' gas velocity (uniform, upward), velocity
 * gradient (zero) and pressure gradient (hydrostatic air), and reads back the
 * void fraction and the momentum source per cell. It prints, every 10 steps,
 * the server's particle count and kinetic energy (its DEM summary), the
 * upward force the gas exerts on the bed (the sum of -source x volume) and
 * the solid volume the cells hold (the sum of (1 - void fraction) x volume).
 *
 * Options: --steps N (default 100), --velocity U (interstitial, m/s, default
 * 0.5), --start-time T (s, default 0: the clock of a server restarted from a
 * checkpoint, whose time it must match), --kill-at-step K (the process kills itself before sending step K's
 * fields: used by the test suite to check how the server copes), --output-every K (after every K-th
 * step, ask the server to write its output, as a CFD code does when it writes a time: OUTPUT), --mesh-scale S
 * (the mesh spans S times the box along each axis from its lower corner: below 1 it leaves particles outside, which the
 * server must refuse).
 */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "winnow/client.h"

/* The mesh: NX x NY x NZ cubic-ish cells over the case's box. */
enum { NX = 4, NY = 4, NZ = 12, N = NX * NY * NZ };
static const double box[3] = {0.0176, 0.0176, 0.06}; /* m, as case.toml's walls */
static const double air_density = 1.2, air_viscosity = 1.8e-5, gravity = -9.81;
static const double time_step = 2e-4; /* s, the CFD step */

static double centres[3 * N], volumes[N];
static double velocity[3 * N], velocity_gradient[9 * N], pressure_gradient[3 * N];
static double void_fraction[N], source[3 * N], drag_coefficient[N], particle_velocity[3 * N];

static void make_mesh(double scale) {
  const double h[3] = {scale * box[0] / NX, scale * box[1] / NY, scale * box[2] / NZ};
  int c = 0;
  for (int k = 0; k < NZ; ++k)
    for (int j = 0; j < NY; ++j)
      for (int i = 0; i < NX; ++i, ++c) {
        centres[3 * c] = (i + 0.5) * h[0];
        centres[3 * c + 1] = (j + 0.5) * h[1];
        centres[3 * c + 2] = (k + 0.5) * h[2];
        volumes[c] = h[0] * h[1] * h[2];
      }
}

/* The prescribed flow: uniform upward air, hydrostatic pressure (dP/dz = rho g). */
static void prescribe_flow(double u) {
  memset(velocity_gradient, 0, sizeof velocity_gradient);
  for (int c = 0; c < N; ++c) {
    velocity[3 * c] = velocity[3 * c + 1] = 0.0;
    velocity[3 * c + 2] = u;
    pressure_gradient[3 * c] = pressure_gradient[3 * c + 1] = 0.0;
    pressure_gradient[3 * c + 2] = air_density * gravity;
  }
}

static void report(const winnow_client* c, long step, double time) {
  double force = 0.0, solid = 0.0, dem[WINNOW_DEM_SUMMARY_VALUES] = {0};
  for (int k = 0; k < N; ++k) {
    force -= source[3 * k + 2] * volumes[k]; /* source is the force on the gas */
    solid += (1.0 - void_fraction[k]) * volumes[k];
  }
  winnow_dem_summary(c, dem); /* zeros if the server sent none */
  printf("step %4ld  t = %.4f s  %.0f particles  KE %.3e J  gas force on the bed %.6e N  "
         "solid volume in the cells %.9e m^3\n",
         step, time, dem[WINNOW_SUMMARY_PARTICLES], dem[WINNOW_SUMMARY_KINETIC_ENERGY], force, solid);
}

static int fail(winnow_client* c, const char* what, int rc) {
  fprintf(stderr, "prescribed_flow: %s failed (%s): %s\n", what, winnow_status_name(rc), winnow_last_error(c));
  winnow_close(c);
  return 1;
}

int main(int argc, char** argv) {
  long steps = 100, kill_at = -1, output_every = 0;
  double u = 0.5, start_time = 0.0, mesh_scale = 1.0;
  if (argc < 2) {
    fprintf(stderr, "usage: %s ADDRESS [--steps N] [--velocity U] [--start-time T] [--kill-at-step K] [--output-every K] [--mesh-scale S]\n", argv[0]);
    return 2;
  }
  for (int a = 2; a + 1 < argc; a += 2) {
    if (!strcmp(argv[a], "--steps")) steps = atol(argv[a + 1]);
    else if (!strcmp(argv[a], "--velocity")) u = atof(argv[a + 1]);
    else if (!strcmp(argv[a], "--start-time")) start_time = atof(argv[a + 1]);
    else if (!strcmp(argv[a], "--kill-at-step")) kill_at = atol(argv[a + 1]);
    else if (!strcmp(argv[a], "--output-every")) output_every = atol(argv[a + 1]);
    else if (!strcmp(argv[a], "--mesh-scale")) mesh_scale = atof(argv[a + 1]);
    else {
      fprintf(stderr, "prescribed_flow: unknown option %s\n", argv[a]);
      return 2;
    }
  }
  make_mesh(mesh_scale);
  prescribe_flow(u);

  winnow_options options;
  winnow_options_init(&options);
  options.client_name = "prescribed_flow example";
  options.timeout_seconds = 120.0;
  winnow_client* c = NULL;
  int rc = winnow_connect(argv[1], &options, &c);
  if (rc) return fail(c, "connect", rc);
  if ((rc = winnow_send_mesh(c, 0, N, centres, volumes, time_step, start_time, void_fraction))) return fail(c, "mesh", rc);
  memset(source, 0, sizeof source);
  report(c, 0, start_time);
  for (long k = 1; k <= steps; ++k) {
    if (k == kill_at) raise(SIGKILL);
    rc = winnow_exchange(c, k, air_density, air_viscosity, time_step, velocity, velocity_gradient, pressure_gradient,
                         void_fraction, source, drag_coefficient, particle_velocity);
    if (rc) return fail(c, "exchange", rc);
    if (output_every > 0 && k % output_every == 0 && (rc = winnow_request_output(c, k))) return fail(c, "output", rc);
    if (k % 10 == 0 || k == steps) report(c, k, winnow_server_time(c));
  }
  rc = winnow_close(c);
  if (rc) {
    fprintf(stderr, "prescribed_flow: closing the link failed (%s)\n", winnow_status_name(rc));
    return 1;
  }
  return 0;
}
