/*
 * The C client library (include/winnow/client.h) over the wire format and
 * the transports: the client side of "The conversation" in
 * docs/protocol.md. No global state, no printing, no exit(): every failure
 * is a status code and words in the client's error buffer.
 */
#include "winnow/client.h"

#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "link/token.h"
#include "link/transport.h"
#include "link/wire.h"

/* The largest non-RESULTS reply: an ERROR with the longest text. */
#define REPLY_MAX_PAYLOAD (8u + WINNOW_WIRE_MAX_TEXT)
/* How long a failing client waits to send its own ERROR, or to pick up one
 * the server sent before it closed: the peer may be stuck, and this is only
 * for better words. */
#define COURTESY_SECONDS 0.25

struct winnow_client {
  int fd;
  double timeout;
  uint32_t capabilities; /* granted by WELCOME */
  int64_t max_cells;     /* options.max_cells: bounds the mesh, hence RESULTS */
  uint64_t cells;        /* of the last mesh; 0 before the first */
  int64_t last_step;     /* of the last RESULTS */
  double server_time;
  double summary[WINNOW_DEM_SUMMARY_VALUES]; /* of the last RESULTS, when granted */
  int have_summary;
  double timings[WINNOW_EXCHANGE_TIMINGS]; /* of the last exchange */
  int have_timings;
  double waited, received; /* the last expect(): waiting for the first byte, then reading */
  int status;       /* the failure that made the connection unusable, or WINNOW_OK */
  int server_ended; /* the server sent END: nothing more to say to it */
  uint8_t* buffer;  /* receive buffer, reused across steps */
  size_t capacity;
  char error[WINNOW_WIRE_MAX_TEXT + 640]; /* room for the server's longest text and our words around it */
};

/* ---- errors ---------------------------------------------------------------- */

static int vset_error(winnow_client* c, int code, const char* format, va_list args) {
  vsnprintf(c->error, sizeof c->error, format, args);
  return code;
}

/* A bad argument: reported, but nothing was sent, so the connection stays
 * usable. */
static int argument_error(winnow_client* c, const char* format, ...) {
  va_list args;
  int rc;
  va_start(args, format);
  rc = vset_error(c, WINNOW_ERR_ARGUMENT, format, args);
  va_end(args);
  return rc;
}

/* Anything else leaves the conversation in an unknown state: the client is
 * unusable from here on except for winnow_close() (client.h). */
static int fatal(winnow_client* c, int code, const char* format, ...) {
  va_list args;
  va_start(args, format);
  vset_error(c, code, format, args);
  va_end(args);
  c->status = code;
  return code;
}

/* Each call starts with no error; calls after a failure are refused. */
static int begin_call(winnow_client* c) {
  char earlier[sizeof c->error];
  if (c->status == WINNOW_OK) {
    c->error[0] = '\0';
    return WINNOW_OK;
  }
  memcpy(earlier, c->error, sizeof earlier);
  if (strncmp(earlier, "unusable", 8) == 0) return WINNOW_ERR_ARGUMENT; /* already says why */
  return argument_error(c, "unusable after an earlier failure (%s): %s; only winnow_close() may be called",
                        winnow_status_name(c->status), earlier);
}

/* Our own ERROR to the server after we refused one of its messages, so
 * that its log says why the client left (docs/protocol.md: a message that
 * fails is answered with an ERROR). Best effort. */
static void tell_server(winnow_client* c, int code) {
  winnow_wire_message m;
  winnow_msg_error e;
  size_t length = strlen(c->error);
  e.code = (uint32_t)code;
  e.text = c->error;
  e.text_length = (uint32_t)(length < WINNOW_WIRE_MAX_TEXT ? length : WINNOW_WIRE_MAX_TEXT);
  if (winnow_wire_encode_error(&e, &m) == WINNOW_OK) winnow_send_message(c->fd, &m, COURTESY_SECONDS, NULL);
}

/* The server's ERROR: its code when it is one of ours, else SERVER; its
 * words in last_error. */
static int server_error(winnow_client* c, const uint8_t* payload, uint64_t length, const char* waiting_for) {
  winnow_msg_error e;
  winnow_wire_error err;
  int code;
  if (winnow_wire_decode_error(payload, length, &e, &err) != WINNOW_OK)
    return fatal(c, WINNOW_ERR_PROTOCOL, "malformed ERROR from the server in place of %s: %s", waiting_for, err.text);
  code = (e.code >= WINNOW_ERR_ARGUMENT && e.code <= WINNOW_ERR_SERVER) ? (int)e.code : WINNOW_ERR_SERVER;
  return fatal(c, code, "server: %.*s", (int)e.text_length, e.text);
}

/* ---- receiving ------------------------------------------------------------- */

/* Words for a failed receive: which message of which step we waited for. */
static int receive_failed(winnow_client* c, int rc, const char* waiting_for, const winnow_wire_error* err) {
  if (rc == WINNOW_ERR_CLOSED)
    return fatal(c, rc, "the server closed the connection while the client waited for %s: %s", waiting_for, err->text);
  if (rc == WINNOW_ERR_TIMEOUT) {
    fatal(c, rc, "timed out after %g s waiting for %s: %s", c->timeout, waiting_for, err->text);
    tell_server(c, rc);
    return rc;
  }
  fatal(c, rc, "waiting for %s: %s", waiting_for, err->text);
  if (rc == WINNOW_ERR_PROTOCOL || rc == WINNOW_ERR_VERSION || rc == WINNOW_ERR_TOO_LARGE) tell_server(c, rc);
  return rc;
}

/* Receives the next message and accepts it only when it is `type` (for
 * `step` when step >= 0): an ERROR becomes the server's code, an END the end
 * of the run, anything else a protocol error naming both. */
static int expect(winnow_client* c, uint16_t type, int64_t step, uint64_t max_payload, const char* waiting_for,
                  winnow_wire_header* h) {
  winnow_wire_error err;
  /* The wait for the first byte (the server at work) is timed apart from
   * the reading, whose waits then get what is left of the timeout. */
  double t0 = winnow_monotonic_seconds(), t1, left;
  int rc = winnow_wait_readable(c->fd, c->timeout, &err);
  t1 = winnow_monotonic_seconds();
  c->waited = t1 - t0;
  c->received = 0.0;
  if (rc == WINNOW_ERR_TIMEOUT) snprintf(err.text, sizeof err.text, "no message within %g s", c->timeout);
  if (rc) return receive_failed(c, rc, waiting_for, &err);
  left = c->timeout - c->waited;
  rc = winnow_receive_message_into(c->fd, max_payload < REPLY_MAX_PAYLOAD ? REPLY_MAX_PAYLOAD : max_payload,
                                   left > 1e-3 ? left : 1e-3, h, &c->buffer, &c->capacity, &err);
  c->received = winnow_monotonic_seconds() - t1;
  if (rc) return receive_failed(c, rc, waiting_for, &err);
  if (h->type == type && (step < 0 || h->step == step)) return WINNOW_OK;
  if (h->type == WINNOW_MSG_ERROR) return server_error(c, c->buffer, h->length, waiting_for);
  if (h->type == WINNOW_MSG_END) {
    c->server_ended = 1;
    return fatal(c, WINNOW_ERR_CLOSED, "the server ended the run (END, step %" PRId64 ") in place of %s", h->step,
                 waiting_for);
  }
  fatal(c, WINNOW_ERR_PROTOCOL, "expected %s from the server, got %s (step %" PRId64 ")", waiting_for,
        winnow_message_name(h->type), h->step);
  tell_server(c, WINNOW_ERR_PROTOCOL);
  return WINNOW_ERR_PROTOCOL;
}

/* ---- sending --------------------------------------------------------------- */

/* A send that failed because the server closed may have followed an ERROR
 * the server sent first (it refused our previous message): pick it up for
 * its words, briefly. */
static int salvage_server_error(winnow_client* c, const char* sending) {
  winnow_wire_header h;
  winnow_wire_error err;
  if (winnow_receive_message_into(c->fd, REPLY_MAX_PAYLOAD, COURTESY_SECONDS, &h, &c->buffer, &c->capacity, &err) ==
          WINNOW_OK &&
      h.type == WINNOW_MSG_ERROR)
    return server_error(c, c->buffer, h.length, sending);
  return WINNOW_OK;
}

static int send_or_fail(winnow_client* c, const winnow_wire_message* m, const char* sending) {
  winnow_wire_error err;
  int rc = winnow_send_message(c->fd, m, c->timeout, &err);
  if (rc == WINNOW_OK) return rc;
  if ((rc == WINNOW_ERR_CLOSED || rc == WINNOW_ERR_IO) && salvage_server_error(c, sending)) return c->status;
  /* The transport's words already name the message and its step. */
  return fatal(c, rc, "%s", err.text);
}

/* ---- options and token ----------------------------------------------------- */

void winnow_options_init(winnow_options* options) {
  if (!options) return;
  options->timeout_seconds = 600.0;
  options->token = NULL;
  options->client_name = "winnow-client";
  options->capabilities = WINNOW_CAP_IMPLICIT_DRAG | WINNOW_CAP_DEM_SUMMARY;
  options->part = 0;
  options->parts = 1;
  options->max_cells = 16777216;
}

static int check_options(winnow_client* c, const char* address, const winnow_options* o) {
  winnow_address parsed;
  winnow_wire_error err;
  if (!address) return fatal(c, WINNOW_ERR_ARGUMENT, "address is NULL");
  if (winnow_parse_address(address, &parsed, &err)) return fatal(c, WINNOW_ERR_ARGUMENT, "%s", err.text);
  if (!isfinite(o->timeout_seconds) || o->timeout_seconds <= 0)
    return fatal(c, WINNOW_ERR_ARGUMENT, "options.timeout_seconds is %g; it must be a finite number of seconds > 0",
                 o->timeout_seconds);
  if (o->parts < 1 || o->part < 0 || o->part >= o->parts)
    return fatal(c, WINNOW_ERR_ARGUMENT, "options.part is %" PRId32 " of parts %" PRId32 "; need 0 <= part < parts",
                 o->part, o->parts);
  if (o->max_cells < 1)
    return fatal(c, WINNOW_ERR_ARGUMENT, "options.max_cells is %" PRId64 "; it must be at least 1", o->max_cells);
  if (o->client_name && strlen(o->client_name) > WINNOW_WIRE_MAX_NAME)
    return fatal(c, WINNOW_ERR_ARGUMENT, "options.client_name is %zu bytes; the protocol allows %u",
                 strlen(o->client_name), WINNOW_WIRE_MAX_NAME);
  if (o->token && strlen(o->token) > WINNOW_WIRE_MAX_TOKEN)
    return fatal(c, WINNOW_ERR_ARGUMENT, "options.token is %zu bytes; the protocol allows %u", strlen(o->token),
                 WINNOW_WIRE_MAX_TOKEN);
  return WINNOW_OK;
}

/* The token: options.token, else the environment's (link/token.h). */
static int resolve_token(winnow_client* c, const winnow_options* o, char* buf, const char** token, uint32_t* length) {
  winnow_wire_error err;
  int rc;
  *token = buf;
  *length = 0;
  if (o->token) {
    *token = o->token;
    *length = (uint32_t)strlen(o->token);
    return WINNOW_OK;
  }
  if ((rc = winnow_token_from_environment(buf, length, &err))) return fatal(c, rc, "%s", err.text);
  return WINNOW_OK;
}

/* ---- connect: HELLO / WELCOME ---------------------------------------------- */

/* Sends HELLO with the token already resolved into `hello`. */
static int send_hello(winnow_client* c, const winnow_options* o, winnow_msg_hello* hello_in) {
  winnow_msg_hello hello = *hello_in;
  winnow_wire_message m;
  hello.capabilities = o->capabilities;
  hello.part = (uint32_t)o->part;
  hello.parts = (uint32_t)o->parts;
  hello.name = o->client_name ? o->client_name : "winnow-client";
  hello.name_length = (uint32_t)strlen(hello.name);
  if (winnow_wire_encode_hello(&hello, &m) != WINNOW_OK)
    return fatal(c, WINNOW_ERR_ARGUMENT, "cannot encode HELLO (token or name too long)");
  return send_or_fail(c, &m, "HELLO");
}

static int receive_welcome(winnow_client* c, uint32_t asked) {
  winnow_wire_header h;
  winnow_msg_welcome w;
  winnow_wire_error err;
  int rc = expect(c, WINNOW_MSG_WELCOME, -1, 8u + WINNOW_WIRE_MAX_NAME, "WELCOME", &h);
  if (rc) return rc;
  if (winnow_wire_decode_welcome(c->buffer, h.length, &w, &err) != WINNOW_OK) {
    fatal(c, WINNOW_ERR_PROTOCOL, "malformed WELCOME: %s", err.text);
    tell_server(c, WINNOW_ERR_PROTOCOL);
    return WINNOW_ERR_PROTOCOL;
  }
  /* Granted is a subset of asked (docs/protocol.md); a server that grants
   * more is not trusted with the extra. */
  c->capabilities = w.capabilities & asked;
  return WINNOW_OK;
}

int winnow_connect(const char* address, const winnow_options* options, winnow_client** client) {
  char token[WINNOW_TOKEN_BUFFER];
  winnow_msg_hello hello;
  winnow_options o;
  winnow_client* c;
  winnow_wire_error err;
  int rc;
  if (!client) return WINNOW_ERR_ARGUMENT;
  *client = c = (winnow_client*)calloc(1, sizeof *c);
  if (!c) return WINNOW_ERR_MEMORY;
  c->fd = -1;
  if (options)
    o = *options;
  else
    winnow_options_init(&o);
  /* Everything that can be wrong locally is found before the network is
   * touched. */
  if ((rc = check_options(c, address, &o)) || (rc = resolve_token(c, &o, token, &hello.token, &hello.token_length)))
    return rc;
  c->timeout = o.timeout_seconds;
  c->max_cells = o.max_cells;
  rc = winnow_dial(address, c->timeout, &c->fd, &err);
  if (rc)
    fatal(c, rc, "%s", err.text);
  else
    rc = send_hello(c, &o, &hello);
  memset(token, 0, sizeof token); /* the secret need not linger on the stack */
  return rc ? rc : receive_welcome(c, o.capabilities);
}

uint32_t winnow_capabilities(const winnow_client* client) { return client ? client->capabilities : 0u; }

double winnow_server_time(const winnow_client* client) { return client ? client->server_time : 0.0; }

int winnow_server_ended(const winnow_client* client) { return client ? client->server_ended : 0; }

/* ---- RESULTS --------------------------------------------------------------- */

/* Receives RESULTS of `step` for the mesh's cells and checks its shape
 * against what was granted. */
static int receive_results(winnow_client* c, int64_t step, uint64_t cells, winnow_msg_results* r) {
  char waiting_for[64];
  winnow_wire_header h;
  winnow_wire_error err;
  int drag = (c->capabilities & WINNOW_CAP_IMPLICIT_DRAG) != 0, rc;
  int summary = (c->capabilities & WINNOW_CAP_DEM_SUMMARY) != 0;
  snprintf(waiting_for, sizeof waiting_for, "RESULTS of step %" PRId64, step);
  /* Room for either flag setting, so that a mismatch is named, not TOO_LARGE. */
  if ((rc = expect(c, WINNOW_MSG_RESULTS, step, winnow_wire_results_size(cells, 1) + 8 * WINNOW_DEM_SUMMARY_VALUES,
                   waiting_for, &h)))
    return rc;
  rc = winnow_wire_decode_results(c->buffer, h.length, h.flags, (uint64_t)c->max_cells, r, &err);
  if (rc == WINNOW_OK && r->implicit_drag != drag)
    rc = fatal(c, WINNOW_ERR_PROTOCOL, "%s %s the implicit-drag arrays, but the server %s IMPLICIT_DRAG", waiting_for,
               r->implicit_drag ? "carry" : "lack", drag ? "granted" : "did not grant");
  else if (rc == WINNOW_OK && r->dem_summary != summary)
    rc = fatal(c, WINNOW_ERR_PROTOCOL, "%s %s the DEM summary, but the server %s DEM_SUMMARY", waiting_for,
               r->dem_summary ? "carry" : "lack", summary ? "granted" : "did not grant");
  else if (rc == WINNOW_OK && r->cells != cells)
    rc = fatal(c, WINNOW_ERR_DATA, "%s carry %" PRIu64 " cells, but the mesh has %" PRIu64, waiting_for, r->cells,
               cells);
  else if (rc != WINNOW_OK)
    rc = fatal(c, rc, "%s: %s (the mesh has %" PRIu64 " cells)", waiting_for, err.text, cells);
  if (rc) tell_server(c, rc);
  return rc;
}

static void copy_out(double* to, const double* from, uint64_t count) {
  if (to) memcpy(to, from, (size_t)count * sizeof(double));
}

/* ---- MESH ------------------------------------------------------------------ */

static int check_mesh_args(winnow_client* c, int64_t step, int64_t n, const double* centres, const double* volumes,
                           double time_step, double start_time) {
  if (n < 1) return argument_error(c, "winnow_send_mesh: n is %" PRId64 "; a mesh has at least 1 cell", n);
  if (n > c->max_cells)
    return argument_error(c, "winnow_send_mesh: n is %" PRId64 ", above options.max_cells = %" PRId64, n,
                          c->max_cells);
  if (!centres || !volumes)
    return argument_error(c, "winnow_send_mesh: the %s array is NULL", centres ? "volumes" : "centres");
  if (!isfinite(time_step) || time_step <= 0)
    return argument_error(c, "winnow_send_mesh: time_step is %g; it must be finite and > 0", time_step);
  if (!isfinite(start_time))
    return argument_error(c, "winnow_send_mesh: start_time is %g; it must be finite", start_time);
  /* A first mesh may start at any step >= 0 (a restart); a new mesh between
   * steps applies from the step last completed, whose FIELDS come next. */
  if (c->cells == 0 && step < 0)
    return argument_error(c, "winnow_send_mesh: step is %" PRId64 "; it must be >= 0", step);
  if (c->cells != 0 && step != c->last_step)
    return argument_error(c, "winnow_send_mesh: step is %" PRId64 ", but a new mesh must be sent for the last step, %" PRId64,
                          step, c->last_step);
  return WINNOW_OK;
}

int winnow_send_mesh(winnow_client* client, int64_t step, int64_t n, const double* centres, const double* volumes,
                     double time_step, double start_time, double* void_fraction) {
  winnow_client* c = client;
  winnow_msg_mesh mesh;
  winnow_msg_results r;
  winnow_wire_message m;
  char sending[64];
  int rc;
  if (!c) return WINNOW_ERR_ARGUMENT;
  if ((rc = begin_call(c)) || (rc = check_mesh_args(c, step, n, centres, volumes, time_step, start_time))) return rc;
  mesh.cells = (uint64_t)n;
  mesh.time_step = time_step;
  mesh.start_time = start_time;
  mesh.centres = centres;
  mesh.volumes = volumes;
  if (winnow_wire_encode_mesh(step, &mesh, &m) != WINNOW_OK)
    return argument_error(c, "winnow_send_mesh: a mesh of %" PRId64 " cells cannot be encoded on this host", n);
  snprintf(sending, sizeof sending, "MESH of step %" PRId64, step);
  if ((rc = send_or_fail(c, &m, sending)) || (rc = receive_results(c, step, (uint64_t)n, &r))) return rc;
  copy_out(void_fraction, r.void_fraction, r.cells);
  c->cells = r.cells;
  c->last_step = step;
  c->server_time = r.time;
  return WINNOW_OK;
}

/* ---- FIELDS / RESULTS ------------------------------------------------------ */

static int check_positive(winnow_client* c, const char* name, double v) {
  if (!isfinite(v) || v <= 0) return argument_error(c, "winnow_exchange: %s is %g; it must be finite and > 0", name, v);
  return WINNOW_OK;
}

static int check_exchange_args(winnow_client* c, int64_t step, double density, double viscosity, double time_step,
                               const double* u, const double* grad_u, const double* grad_p, const double* eps,
                               const double* source) {
  int rc;
  if (c->cells == 0) return argument_error(c, "winnow_exchange: no mesh yet; call winnow_send_mesh first");
  if (c->last_step == INT64_MAX || step != c->last_step + 1)
    return argument_error(c, "winnow_exchange: step is %" PRId64 ", but the next step is %" PRId64 " (one more than the last)",
                          step, c->last_step + (c->last_step < INT64_MAX));
  if ((rc = check_positive(c, "density", density)) || (rc = check_positive(c, "viscosity", viscosity)) ||
      (rc = check_positive(c, "time_step", time_step)))
    return rc;
  if (!u || !grad_u || !grad_p || !eps || !source)
    return argument_error(c, "winnow_exchange: the %s array is NULL",
                          !u ? "velocity" : !grad_u ? "velocity_gradient" : !grad_p ? "pressure_gradient"
                          : !eps ? "void_fraction" : "source");
  return WINNOW_OK;
}

int winnow_exchange(winnow_client* client, int64_t step, double density, double viscosity, double time_step,
                    const double* velocity, const double* velocity_gradient, const double* pressure_gradient,
                    double* void_fraction, double* source, double* drag_coefficient, double* particle_velocity) {
  winnow_client* c = client;
  winnow_msg_fields f;
  winnow_msg_results r;
  winnow_wire_message m;
  char sending[64];
  int rc;
  double t0 = winnow_monotonic_seconds(), t1, t2, t3;
  if (!c) return WINNOW_ERR_ARGUMENT;
  if ((rc = begin_call(c)) || (rc = check_exchange_args(c, step, density, viscosity, time_step, velocity,
                                                        velocity_gradient, pressure_gradient, void_fraction, source)))
    return rc;
  f.cells = c->cells;
  f.density = density;
  f.viscosity = viscosity;
  f.time_step = time_step;
  f.velocity = velocity;
  f.velocity_gradient = velocity_gradient;
  f.pressure_gradient = pressure_gradient;
  if (winnow_wire_encode_fields(step, &f, &m) != WINNOW_OK)
    return argument_error(c, "winnow_exchange: FIELDS of %" PRIu64 " cells cannot be encoded on this host", c->cells);
  snprintf(sending, sizeof sending, "FIELDS of step %" PRId64, step);
  t1 = winnow_monotonic_seconds();
  if ((rc = send_or_fail(c, &m, sending))) return rc;
  t2 = winnow_monotonic_seconds();
  if ((rc = receive_results(c, step, c->cells, &r))) return rc;
  t3 = t2 + c->waited + c->received; /* expect() ran first in receive_results */
  copy_out(void_fraction, r.void_fraction, r.cells);
  copy_out(source, r.source, 3 * r.cells);
  if (r.implicit_drag) {
    copy_out(drag_coefficient, r.drag_coefficient, r.cells);
    copy_out(particle_velocity, r.particle_velocity, 3 * r.cells);
  }
  c->last_step = step;
  c->server_time = r.time;
  if (r.dem_summary) memcpy(c->summary, r.summary, sizeof c->summary);
  c->have_summary = r.dem_summary;
  c->timings[WINNOW_TIMING_ENCODE] = t1 - t0;
  c->timings[WINNOW_TIMING_SEND] = t2 - t1;
  c->timings[WINNOW_TIMING_WAIT] = c->waited;
  c->timings[WINNOW_TIMING_RECEIVE] = c->received;
  c->timings[WINNOW_TIMING_DECODE] = winnow_monotonic_seconds() - t3;
  c->have_timings = 1;
  return WINNOW_OK;
}

void winnow_fields_init(winnow_fields* fields) {
  if (fields) memset(fields, 0, sizeof *fields);
}

void winnow_results_init(winnow_results* results) {
  if (results) memset(results, 0, sizeof *results);
}

int winnow_exchange_fields(winnow_client* client, int64_t step, const winnow_fields* fields, winnow_results* results) {
  if (!client) return WINNOW_ERR_ARGUMENT;
  if (!fields || !results) {
    const int rc = begin_call(client);
    if (rc) return rc;
    return argument_error(client, "winnow_exchange_fields: the %s struct is NULL", fields ? "results" : "fields");
  }
  return winnow_exchange(client, step, fields->density, fields->viscosity, fields->time_step, fields->velocity,
                         fields->velocity_gradient, fields->pressure_gradient, results->void_fraction, results->source,
                         results->drag_coefficient, results->particle_velocity);
}

/* WINNOW_VERSION_STRING comes from the project's version (src/link/CMakeLists.txt). */
const char* winnow_version(void) { return WINNOW_VERSION_STRING; }

int winnow_exchange_timings(const winnow_client* client, double* seconds) {
  if (!client || !seconds || !client->have_timings) return WINNOW_ERR_ARGUMENT;
  memcpy(seconds, client->timings, sizeof client->timings);
  return WINNOW_OK;
}

int winnow_dem_summary(const winnow_client* client, double* summary) {
  if (!client || !summary || !client->have_summary) return WINNOW_ERR_ARGUMENT;
  memcpy(summary, client->summary, sizeof client->summary);
  return WINNOW_OK;
}

/* ---- OUTPUT ---------------------------------------------------------------- */

int winnow_request_output(winnow_client* client, int64_t step) {
  winnow_client* c = client;
  winnow_wire_message m;
  char sending[64];
  int rc;
  if (!c) return WINNOW_ERR_ARGUMENT;
  if ((rc = begin_call(c))) return rc;
  if (c->cells == 0) return argument_error(c, "winnow_request_output: no mesh yet; call winnow_send_mesh first");
  /* The server holds only the state after the last step (docs/protocol.md,
   * OUTPUT: "for the state after step k"). */
  if (step != c->last_step)
    return argument_error(c, "winnow_request_output: step is %" PRId64 ", but the server's state is that after step %" PRId64,
                          step, c->last_step);
  winnow_wire_encode_empty(WINNOW_MSG_OUTPUT, step, &m);
  snprintf(sending, sizeof sending, "OUTPUT of step %" PRId64, step);
  return send_or_fail(c, &m, sending);
}

/* ---- errors in words ------------------------------------------------------- */

const char* winnow_last_error(const winnow_client* client) {
  return client ? client->error : "no client (the winnow_client pointer is NULL)";
}

const char* winnow_status_name(int status) {
  static const char* const names[] = {
      "WINNOW_OK",           "WINNOW_ERR_ARGUMENT", "WINNOW_ERR_CONNECT", "WINNOW_ERR_TIMEOUT", "WINNOW_ERR_CLOSED",
      "WINNOW_ERR_IO",       "WINNOW_ERR_PROTOCOL", "WINNOW_ERR_VERSION", "WINNOW_ERR_DATA",    "WINNOW_ERR_AUTH",
      "WINNOW_ERR_TOO_LARGE", "WINNOW_ERR_MEMORY",  "WINNOW_ERR_SERVER"};
  if (status < 0 || status >= (int)(sizeof names / sizeof names[0])) return "WINNOW_ERR_UNKNOWN";
  return names[status];
}

/* ---- END / END ------------------------------------------------------------- */

/* END, then the server's END; a server that has already closed is a clean
 * end too (it may close right after its END). */
static int end_run(winnow_client* c) {
  winnow_wire_message m;
  winnow_wire_header h;
  winnow_wire_error err;
  int rc;
  winnow_wire_encode_empty(WINNOW_MSG_END, c->cells ? c->last_step : 0, &m);
  rc = winnow_send_message(c->fd, &m, c->timeout, &err);
  if (rc == WINNOW_ERR_CLOSED) return WINNOW_OK;
  if (rc) return rc;
  rc = winnow_receive_message_into(c->fd, REPLY_MAX_PAYLOAD, c->timeout, &h, &c->buffer, &c->capacity, &err);
  if (rc == WINNOW_ERR_CLOSED) return WINNOW_OK;
  if (rc) return rc;
  if (h.type == WINNOW_MSG_END) return WINNOW_OK;
  if (h.type == WINNOW_MSG_ERROR) return server_error(c, c->buffer, h.length, "END");
  return WINNOW_ERR_PROTOCOL;
}

int winnow_close(winnow_client* client) {
  int rc = WINNOW_OK;
  if (!client) return WINNOW_OK;
  if (client->fd >= 0 && client->status == WINNOW_OK && !client->server_ended) rc = end_run(client);
  winnow_socket_close(client->fd);
  free(client->buffer);
  free(client);
  return rc;
}
