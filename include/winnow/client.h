/*
 * Winnow C client library: how a CFD code couples to the Winnow DEM server
 * (`winnow dem serve`). Pure C (C99); usable from C, C++, and Fortran through
 * ISO_C_BINDING (every argument is a pointer, a size_t/int64_t/int32_t, or a
 * double). The wire protocol it speaks is docs/protocol.md.
 *
 * Order of calls:
 *
 *   winnow_client* c;
 *   winnow_connect("tcp://127.0.0.1:5000", NULL, &c);        // HELLO / WELCOME
 *   winnow_send_mesh(c, 0, n, centres, volumes, dt, t0, eps); // MESH / RESULTS
 *   winnow_fields in;   winnow_fields_init(&in);            // name the arrays once
 *   winnow_results out; winnow_results_init(&out);
 *   in.velocity = u; ...; out.void_fraction = eps; ...
 *   for (k = 1; ...; ++k)
 *     winnow_exchange_fields(c, k, &in, &out);                // FIELDS / RESULTS
 *   winnow_close(c);                                         // END / END
 *
 * (winnow_exchange, the same call with twelve positional arguments, is kept
 * for codes written against it.) From Fortran: include/winnow/winnow.f90,
 * a Fortran 2003 module of ISO_C_BINDING interfaces to these functions.
 *
 * Every function returns a winnow_status code (WINNOW_OK = 0). After a
 * failure, winnow_last_error(c) says what went wrong in words (including the
 * server's own text when the server sent an ERROR), and the connection is
 * unusable except for winnow_close().
 *
 * Thread-compatible: no global state; one client may be used by one thread at
 * a time; separate clients are independent (e.g. one per MPI rank).
 * Arrays are caller-owned, float64, per cell, vectors as x y z per cell
 * (array of structures); the velocity gradient is the row-major Jacobian
 * grad_u[9c + 3i + j] = du_i/dx_j. The library never keeps a caller's pointer
 * past the call.
 */
#ifndef WINNOW_CLIENT_H
#define WINNOW_CLIENT_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(_WIN32)
#define WINNOW_API
#elif defined(__GNUC__)
#define WINNOW_API __attribute__((visibility("default")))
#else
#define WINNOW_API
#endif

#define WINNOW_PROTOCOL_VERSION 1

/* The version of this library, "MAJOR.MINOR.PATCH" (the project's version,
 * set in one place: the top-level CMakeLists.txt), so that a code can say
 * what it runs against. */
WINNOW_API const char* winnow_version(void);

/* Status codes; the same numbers as the protocol's ERROR codes. */
typedef enum winnow_status {
  WINNOW_OK = 0,
  WINNOW_ERR_ARGUMENT = 1,  /* a bad argument to this call */
  WINNOW_ERR_CONNECT = 2,   /* could not connect (or listen) */
  WINNOW_ERR_TIMEOUT = 3,   /* a wait ran past its timeout */
  WINNOW_ERR_CLOSED = 4,    /* the peer closed the connection */
  WINNOW_ERR_IO = 5,        /* a socket error */
  WINNOW_ERR_PROTOCOL = 6,  /* malformed/truncated message, or out of order */
  WINNOW_ERR_VERSION = 7,   /* unsupported protocol version */
  WINNOW_ERR_DATA = 8,      /* unusable data: cell count, NaN, volume <= 0 */
  WINNOW_ERR_AUTH = 9,      /* missing or wrong token */
  WINNOW_ERR_TOO_LARGE = 10,/* a length above the receiver's maximum */
  WINNOW_ERR_MEMORY = 11,   /* out of memory */
  WINNOW_ERR_SERVER = 12    /* the DEM server failed; see winnow_last_error */
} winnow_status;

/* Capability bits (HELLO / WELCOME). */
#define WINNOW_CAP_IMPLICIT_DRAG 1u
#define WINNOW_CAP_DEM_SUMMARY 2u

/* The DEM summary that RESULTS carry with WINNOW_CAP_DEM_SUMMARY: indices
 * into the array winnow_dem_summary() fills. */
#define WINNOW_DEM_SUMMARY_VALUES 8
#define WINNOW_SUMMARY_PARTICLES 0      /* particle count (as a double) */
#define WINNOW_SUMMARY_KINETIC_ENERGY 1 /* translational + rotational, J */
#define WINNOW_SUMMARY_VELOCITY_X 2     /* mass-weighted mean particle velocity, m/s (x, y, z at 2, 3, 4) */
#define WINNOW_SUMMARY_MASS 5           /* total particle mass, kg */
#define WINNOW_SUMMARY_SUBSTEPS 6       /* DEM sub-steps taken in the step */
#define WINNOW_SUMMARY_DEM_SECONDS 7    /* the server's wall time for the step (DEM and coupling), s */

typedef struct winnow_client winnow_client;

/* Connection options. Initialise with winnow_options_init(); every field
 * has a usable default. */
typedef struct winnow_options {
  /* Seconds any single wait (connect, send, receive) may take before the
   * call fails with WINNOW_ERR_TIMEOUT. Default 600 (a DEM step of a large
   * bed can take minutes). */
  double timeout_seconds;
  /* Shared secret, or NULL: then the environment variable WINNOW_TOKEN, or
   * the contents of the file named by WINNOW_TOKEN_FILE (a trailing newline
   * is dropped), is used when set. */
  const char* token;
  /* Shown in the server's messages; default "winnow-client". */
  const char* client_name;
  /* WINNOW_CAP_* bits asked for; default WINNOW_CAP_IMPLICIT_DRAG | WINNOW_CAP_DEM_SUMMARY. */
  uint32_t capabilities;
  /* Several connections forming one mesh (one per MPI rank): this one's
   * index and their number. Default 0 and 1. */
  int32_t part;
  int32_t parts;
  /* The most cells a RESULTS message may announce; bounds allocation.
   * Default 16,777,216. */
  int64_t max_cells;
} winnow_options;

WINNOW_API void winnow_options_init(winnow_options* options);

/* Connects to the server at `address` ("tcp://host:port", "host:port",
 * "tcp://[::1]:port", "unix:/path"), sends HELLO and reads WELCOME.
 * `options` may be NULL for the defaults. On success *client is a new
 * client; on failure *client is still set (unless client is NULL) so that
 * winnow_last_error() can say why, and must be released with
 * winnow_close(). */
WINNOW_API int winnow_connect(const char* address, const winnow_options* options, winnow_client** client);

/* Capabilities the server granted (WINNOW_CAP_* bits). */
WINNOW_API uint32_t winnow_capabilities(const winnow_client* client);

/* Sends the mesh: n cells, centres[3n] (m), volumes[n] (m^3), the CFD time
 * step (s) and the CFD clock at `step`. Receives the void fraction of the
 * particles as they are into void_fraction[n] (may be NULL). Call once
 * before the first exchange and again whenever the mesh changes. */
WINNOW_API int winnow_send_mesh(winnow_client* client, int64_t step, int64_t n, const double* centres,
                                const double* volumes, double time_step, double start_time,
                                double* void_fraction);

/* One CFD step: sends the fluid fields of step `step` (one more than the
 * previous exchange or mesh) and waits until the DEM has advanced through
 * it. In: density (kg/m^3), viscosity (Pa s), this step's time step (s),
 * velocity[3n], velocity_gradient[9n], pressure_gradient[3n].
 * Out: void_fraction[n], source[3n] (force per unit cell volume on the
 * fluid, N/m^3), and, when the server granted WINNOW_CAP_IMPLICIT_DRAG,
 * drag_coefficient[n] (kg/(m^3 s)) and particle_velocity[3n] (m/s); either
 * of those two may be NULL if not wanted. */
WINNOW_API int winnow_exchange(winnow_client* client, int64_t step, double density, double viscosity,
                               double time_step, const double* velocity, const double* velocity_gradient,
                               const double* pressure_gradient, double* void_fraction, double* source,
                               double* drag_coefficient, double* particle_velocity);

/* The same call with its arrays named: what winnow_exchange_fields sends
 * and what it fills. Initialise with winnow_fields_init / winnow_results_init
 * (zeros and NULLs), then set the fields; the pointers are the caller's,
 * read or written only during the call. */
typedef struct winnow_fields {
  double density;                   /* kg/m^3 */
  double viscosity;                 /* dynamic, Pa s */
  double time_step;                 /* this CFD step, s */
  const double* velocity;           /* [3n], m/s */
  const double* velocity_gradient;  /* [9n], 1/s, grad_u[9c + 3i + j] = du_i/dx_j */
  const double* pressure_gradient;  /* [3n], Pa/m */
} winnow_fields;

typedef struct winnow_results {
  double* void_fraction;      /* [n], required */
  double* source;             /* [3n], N/m^3 on the fluid, required */
  double* drag_coefficient;   /* [n], kg/(m^3 s), or NULL (WINNOW_CAP_IMPLICIT_DRAG) */
  double* particle_velocity;  /* [3n], m/s, or NULL (WINNOW_CAP_IMPLICIT_DRAG) */
} winnow_results;

WINNOW_API void winnow_fields_init(winnow_fields* fields);
WINNOW_API void winnow_results_init(winnow_results* results);

/* winnow_exchange with its arguments in the two structs: the same message,
 * the same checks, the same results. WINNOW_ERR_ARGUMENT if either struct is
 * NULL. */
WINNOW_API int winnow_exchange_fields(winnow_client* client, int64_t step, const winnow_fields* fields,
                                      winnow_results* results);

/* The DEM time after the last exchange (s). */
WINNOW_API double winnow_server_time(const winnow_client* client);

/* 1 when the server ended the run with END in place of an answer (the DEM
 * reached its end time; the failing call returned WINNOW_ERR_CLOSED): a clean
 * end, not a lost server. 0 otherwise. */
WINNOW_API int winnow_server_ended(const winnow_client* client);

/* The DEM summary of the last exchange (WINNOW_SUMMARY_* indices) into
 * summary[WINNOW_DEM_SUMMARY_VALUES]. WINNOW_ERR_ARGUMENT when the server
 * did not grant WINNOW_CAP_DEM_SUMMARY or no exchange has happened yet. */
WINNOW_API int winnow_dem_summary(const winnow_client* client, double* summary);

/* Where the last winnow_exchange spent its wall time, seconds, into
 * seconds[WINNOW_EXCHANGE_TIMINGS] (WINNOW_TIMING_* indices). The parts are
 * consecutive intervals, so they add up to the call. WINNOW_ERR_ARGUMENT
 * before the first exchange. */
#define WINNOW_EXCHANGE_TIMINGS 5
#define WINNOW_TIMING_ENCODE 0  /* checking the arguments and building FIELDS */
#define WINNOW_TIMING_SEND 1    /* writing FIELDS to the socket */
#define WINNOW_TIMING_WAIT 2    /* from the last byte sent to the first byte of RESULTS: the server's work */
#define WINNOW_TIMING_RECEIVE 3 /* reading RESULTS off the socket */
#define WINNOW_TIMING_DECODE 4  /* checking RESULTS and copying them out */
WINNOW_API int winnow_exchange_timings(const winnow_client* client, double* seconds);

/* Asks the server to write its output for the state after `step`. */
WINNOW_API int winnow_request_output(winnow_client* client, int64_t step);

/* What went wrong in the last failed call ("" if none). Valid until the
 * next call on this client. */
WINNOW_API const char* winnow_last_error(const winnow_client* client);

/* The name of a status code ("WINNOW_ERR_TIMEOUT", ...). */
WINNOW_API const char* winnow_status_name(int status);

/* Ends the run (END, then waits for the server's END), closes the
 * connection and frees the client. Safe on NULL and on a failed client
 * (then it only closes). Returns the status of the END exchange. */
WINNOW_API int winnow_close(winnow_client* client);

#ifdef __cplusplus
}
#endif

#endif /* WINNOW_CLIENT_H */
