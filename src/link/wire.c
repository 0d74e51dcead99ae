/*
 * The wire format of docs/protocol.md ("Framing" and the payload tables).
 * Every length that comes off the wire is checked against the exact size its
 * counts imply before any array is touched, and every size is computed with
 * overflow checks, so that a hostile or broken peer gets an error in words
 * and never a crash or a huge allocation.
 */
#include "link/wire.h"

#include <inttypes.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

/* The float64 arrays go on the wire as they lie in memory (no byte swapping,
 * no copies), which is only right on a little-endian host. */
#if !defined(__BYTE_ORDER__) || !defined(__ORDER_LITTLE_ENDIAN__)
#error "wire.c needs __BYTE_ORDER__ to check that the host is little-endian"
#elif __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "the Winnow wire format is little-endian; big-endian hosts are not supported"
#endif

static const uint8_t magic[4] = {0x57, 0x49, 0x4E, 0x57}; /* "WINW" */

/* Fixed (scalar) parts of each payload, in bytes (docs/protocol.md tables). */
enum {
  hello_fixed = 24,
  welcome_fixed = 8,
  mesh_fixed = 24,
  fields_fixed = 32,
  results_fixed = 16,
  error_fixed = 8
};

/* Formats err->text (when err is given) and returns `code`, so that a
 * failing check reads `return fail(err, CODE, "...", ...)`. */
static int fail(winnow_wire_error* err, int code, const char* format, ...) {
  if (err) {
    va_list args;
    va_start(args, format);
    vsnprintf(err->text, sizeof err->text, format, args);
    va_end(args);
  }
  return code;
}

static int ok(winnow_wire_error* err) {
  if (err) err->text[0] = '\0';
  return WINNOW_OK;
}

/* Little-endian scalar access by memcpy: the host order is the wire order,
 * and memcpy sidesteps alignment and strict-aliasing rules. */
static void put_u16(uint8_t* p, uint16_t v) { memcpy(p, &v, sizeof v); }
static void put_u32(uint8_t* p, uint32_t v) { memcpy(p, &v, sizeof v); }
static void put_u64(uint8_t* p, uint64_t v) { memcpy(p, &v, sizeof v); }
static void put_i64(uint8_t* p, int64_t v) { memcpy(p, &v, sizeof v); }
static void put_f64(uint8_t* p, double v) { memcpy(p, &v, sizeof v); }
static uint16_t get_u16(const uint8_t* p) { uint16_t v; memcpy(&v, p, sizeof v); return v; }
static uint32_t get_u32(const uint8_t* p) { uint32_t v; memcpy(&v, p, sizeof v); return v; }
static uint64_t get_u64(const uint8_t* p) { uint64_t v; memcpy(&v, p, sizeof v); return v; }
static int64_t get_i64(const uint8_t* p) { int64_t v; memcpy(&v, p, sizeof v); return v; }
static double get_f64(const uint8_t* p) { double v; memcpy(&v, p, sizeof v); return v; }

const char* winnow_message_name(uint32_t type) {
  static const char* const names[] = {"unknown", "HELLO",   "WELCOME", "MESH", "FIELDS",
                                      "RESULTS", "OUTPUT", "END",     "ERROR"};
  return type < sizeof names / sizeof names[0] ? names[type] : "unknown";
}

/* ---- sizes ---------------------------------------------------------------- */

/* fixed + per_cell * cells, or UINT64_MAX when that does not fit in 64 bits. */
static uint64_t checked_size(uint64_t fixed, uint64_t per_cell, uint64_t cells) {
  if (cells > (UINT64_MAX - fixed) / per_cell) return UINT64_MAX;
  return fixed + per_cell * cells;
}

/* MESH: 3 centre + 1 volume doubles per cell. */
uint64_t winnow_wire_mesh_size(uint64_t cells) { return checked_size(mesh_fixed, 32, cells); }
/* FIELDS: 3 velocity + 9 gradient + 3 pressure-gradient doubles per cell. */
uint64_t winnow_wire_fields_size(uint64_t cells) { return checked_size(fields_fixed, 120, cells); }
/* RESULTS: 1 + 3 doubles per cell, plus 1 + 3 more with implicit drag. */
uint64_t winnow_wire_results_size(uint64_t cells, int implicit_drag) {
  return checked_size(results_fixed, implicit_drag ? 64 : 32, cells);
}

/* ---- header (docs/protocol.md, "Framing") ---------------------------------- */

void winnow_wire_encode_header(const winnow_wire_header* h, uint8_t out[WINNOW_WIRE_HEADER_SIZE]) {
  memcpy(out, magic, 4);
  put_u16(out + 4, h->version);
  put_u16(out + 6, h->type);
  put_u32(out + 8, h->flags);
  put_u32(out + 12, 0); /* reserved */
  put_u64(out + 16, h->length);
  put_i64(out + 24, h->step);
}

/* Flag bits each type may carry: only RESULTS defines one (IMPLICIT_DRAG). */
static uint32_t allowed_flags(uint16_t type) {
  return type == WINNOW_MSG_RESULTS ? WINNOW_RESULTS_FLAG_IMPLICIT_DRAG | WINNOW_RESULTS_FLAG_DEM_SUMMARY : 0u;
}

/* The DEM summary block that follows RESULTS' arrays when flagged. */
enum { summary_bytes = 8 * WINNOW_DEM_SUMMARY_VALUES };

/* The spec's order: magic, version, type, reserved, length; then flags, then
 * the empty payload of OUTPUT and END. */
int winnow_wire_decode_header(const uint8_t in[WINNOW_WIRE_HEADER_SIZE], uint64_t max_payload,
                              winnow_wire_header* h, winnow_wire_error* err) {
  uint32_t reserved = get_u32(in + 12);
  if (memcmp(in, magic, 4) != 0)
    return fail(err, WINNOW_ERR_PROTOCOL,
                "bad magic 0x%02X 0x%02X 0x%02X 0x%02X (expected \"WINW\"): not a Winnow message", in[0], in[1],
                in[2], in[3]);
  h->version = get_u16(in + 4);
  h->type = get_u16(in + 6);
  h->flags = get_u32(in + 8);
  h->length = get_u64(in + 16);
  h->step = get_i64(in + 24);
  if (h->version != WINNOW_PROTOCOL_VERSION)
    return fail(err, WINNOW_ERR_VERSION, "protocol version %u, but this side speaks only version %d",
                (unsigned)h->version, WINNOW_PROTOCOL_VERSION);
  if (h->type < WINNOW_MSG_HELLO || h->type > WINNOW_MSG_ERROR)
    return fail(err, WINNOW_ERR_PROTOCOL, "unknown message type %u (known: 1 to 8)", (unsigned)h->type);
  if (reserved != 0)
    return fail(err, WINNOW_ERR_PROTOCOL, "%s header has reserved field 0x%08" PRIX32 ", must be 0",
                winnow_message_name(h->type), reserved);
  if (h->length > max_payload)
    return fail(err, WINNOW_ERR_TOO_LARGE, "%s announces a payload of %" PRIu64 " bytes, above the maximum of %" PRIu64,
                winnow_message_name(h->type), h->length, max_payload);
  if (h->flags & ~allowed_flags(h->type))
    return fail(err, WINNOW_ERR_PROTOCOL, "%s header has flags 0x%08" PRIX32 "; bits 0x%08" PRIX32 " are not defined for it",
                winnow_message_name(h->type), h->flags, h->flags & ~allowed_flags(h->type));
  /* OUTPUT and END carry nothing: a length is refused before it is read. */
  if ((h->type == WINNOW_MSG_OUTPUT || h->type == WINNOW_MSG_END) && h->length != 0)
    return fail(err, WINNOW_ERR_PROTOCOL, "%s announces a payload of %" PRIu64 " bytes; it carries none (length 0)",
                winnow_message_name(h->type), h->length);
  return ok(err);
}

/* ---- encoders -------------------------------------------------------------- */

/* Starts a message: the header goes into m->prefix with `scalars` bytes of
 * fixed payload after it; segment 0 covers both. */
static uint8_t* begin(winnow_wire_message* m, uint16_t type, uint32_t flags, int64_t step, uint64_t length,
                      size_t scalars) {
  winnow_wire_header h;
  h.version = WINNOW_PROTOCOL_VERSION;
  h.type = type;
  h.flags = flags;
  h.length = length;
  h.step = step;
  memset(m->prefix, 0, sizeof m->prefix);
  winnow_wire_encode_header(&h, m->prefix);
  m->segment[0].data = m->prefix;
  m->segment[0].size = WINNOW_WIRE_HEADER_SIZE + scalars;
  m->segments = 1;
  m->total = WINNOW_WIRE_HEADER_SIZE + length;
  return m->prefix + WINNOW_WIRE_HEADER_SIZE;
}

/* Appends a caller-owned byte range; empty ranges are left out so that no
 * segment ever points at NULL. */
static void add(winnow_wire_message* m, const void* data, uint64_t size) {
  if (size == 0) return;
  m->segment[m->segments].data = data;
  m->segment[m->segments].size = (size_t)size;
  m->segments++;
}

/* A string field: at most `max` bytes, and not NULL unless empty. */
static int check_string(const char* s, uint32_t length, uint32_t max, const char* what, winnow_wire_error* err) {
  if (length > max)
    return fail(err, WINNOW_ERR_ARGUMENT, "%s is %" PRIu32 " bytes, above the protocol's maximum of %" PRIu32, what,
                length, max);
  if (length > 0 && !s) return fail(err, WINNOW_ERR_ARGUMENT, "%s is NULL but its length is %" PRIu32, what, length);
  return WINNOW_OK;
}

/* An array of count doubles: not NULL, and its byte size fits a size_t. */
static int check_array(const double* a, uint64_t count, const char* what, winnow_wire_error* err) {
  if (!a) return fail(err, WINNOW_ERR_ARGUMENT, "%s array is NULL", what);
  if (count > SIZE_MAX / sizeof(double))
    return fail(err, WINNOW_ERR_ARGUMENT, "%s array of %" PRIu64 " doubles is too large for this host", what, count);
  return WINNOW_OK;
}

/* A payload size for `cells` cells that fits 64 bits (size == UINT64_MAX
 * is the overflow marker of checked_size). */
static int check_cells_size(uint64_t size, const char* type, uint64_t cells, winnow_wire_error* err) {
  if (size == UINT64_MAX)
    return fail(err, WINNOW_ERR_ARGUMENT, "%s of %" PRIu64 " cells does not fit a 64-bit length", type, cells);
  return WINNOW_OK;
}

int winnow_wire_encode_hello(const winnow_msg_hello* msg, winnow_wire_message* m) {
  uint8_t* p;
  if (check_string(msg->token, msg->token_length, WINNOW_WIRE_MAX_TOKEN, "HELLO token", NULL) ||
      check_string(msg->name, msg->name_length, WINNOW_WIRE_MAX_NAME, "HELLO name", NULL))
    return WINNOW_ERR_ARGUMENT;
  p = begin(m, WINNOW_MSG_HELLO, 0, 0, (uint64_t)hello_fixed + msg->token_length + msg->name_length, hello_fixed);
  put_u32(p + 0, msg->capabilities);
  put_u32(p + 4, msg->part);
  put_u32(p + 8, msg->parts);
  put_u32(p + 12, msg->token_length);
  put_u32(p + 16, msg->name_length);
  put_u32(p + 20, 0); /* reserved */
  add(m, msg->token, msg->token_length);
  add(m, msg->name, msg->name_length);
  return WINNOW_OK;
}

int winnow_wire_encode_welcome(const winnow_msg_welcome* msg, winnow_wire_message* m) {
  uint8_t* p;
  if (check_string(msg->name, msg->name_length, WINNOW_WIRE_MAX_NAME, "WELCOME name", NULL)) return WINNOW_ERR_ARGUMENT;
  p = begin(m, WINNOW_MSG_WELCOME, 0, 0, (uint64_t)welcome_fixed + msg->name_length, welcome_fixed);
  put_u32(p + 0, msg->capabilities);
  put_u32(p + 4, msg->name_length);
  add(m, msg->name, msg->name_length);
  return WINNOW_OK;
}

int winnow_wire_encode_mesh(int64_t step, const winnow_msg_mesh* msg, winnow_wire_message* m) {
  uint64_t n = msg->cells, size = winnow_wire_mesh_size(n);
  uint8_t* p;
  if (check_cells_size(size, "MESH", n, NULL) || check_array(msg->centres, 3 * n, "MESH centres", NULL) ||
      check_array(msg->volumes, n, "MESH volumes", NULL))
    return WINNOW_ERR_ARGUMENT;
  p = begin(m, WINNOW_MSG_MESH, 0, step, size, mesh_fixed);
  put_u64(p + 0, n);
  put_f64(p + 8, msg->time_step);
  put_f64(p + 16, msg->start_time);
  add(m, msg->centres, 24 * n);
  add(m, msg->volumes, 8 * n);
  return WINNOW_OK;
}

int winnow_wire_encode_fields(int64_t step, const winnow_msg_fields* msg, winnow_wire_message* m) {
  uint64_t n = msg->cells, size = winnow_wire_fields_size(n);
  uint8_t* p;
  if (check_cells_size(size, "FIELDS", n, NULL) || check_array(msg->velocity, 3 * n, "FIELDS velocity", NULL) ||
      check_array(msg->velocity_gradient, 9 * n, "FIELDS velocity gradient", NULL) ||
      check_array(msg->pressure_gradient, 3 * n, "FIELDS pressure gradient", NULL))
    return WINNOW_ERR_ARGUMENT;
  p = begin(m, WINNOW_MSG_FIELDS, 0, step, size, fields_fixed);
  put_u64(p + 0, n);
  put_f64(p + 8, msg->density);
  put_f64(p + 16, msg->viscosity);
  put_f64(p + 24, msg->time_step);
  add(m, msg->velocity, 24 * n);
  add(m, msg->velocity_gradient, 72 * n);
  add(m, msg->pressure_gradient, 24 * n);
  return WINNOW_OK;
}

int winnow_wire_encode_results(int64_t step, const winnow_msg_results* msg, winnow_wire_message* m) {
  uint64_t n = msg->cells;
  int drag = msg->implicit_drag != 0, summary = msg->dem_summary != 0;
  uint64_t size = winnow_wire_results_size(n, drag);
  uint32_t flags = (drag ? WINNOW_RESULTS_FLAG_IMPLICIT_DRAG : 0u) | (summary ? WINNOW_RESULTS_FLAG_DEM_SUMMARY : 0u);
  uint8_t* p;
  if (check_cells_size(size, "RESULTS", n, NULL) || check_array(msg->void_fraction, n, "RESULTS void fraction", NULL) ||
      check_array(msg->source, 3 * n, "RESULTS source", NULL))
    return WINNOW_ERR_ARGUMENT;
  if (drag && (check_array(msg->drag_coefficient, n, "RESULTS drag coefficient", NULL) ||
               check_array(msg->particle_velocity, 3 * n, "RESULTS particle velocity", NULL)))
    return WINNOW_ERR_ARGUMENT;
  if (summary && (check_array(msg->summary, WINNOW_DEM_SUMMARY_VALUES, "RESULTS DEM summary", NULL) ||
                  size > UINT64_MAX - summary_bytes))
    return WINNOW_ERR_ARGUMENT;
  p = begin(m, WINNOW_MSG_RESULTS, flags, step, size + (summary ? summary_bytes : 0), results_fixed);
  put_u64(p + 0, n);
  put_f64(p + 8, msg->time);
  add(m, msg->void_fraction, 8 * n);
  add(m, msg->source, 24 * n);
  if (drag) {
    add(m, msg->drag_coefficient, 8 * n);
    add(m, msg->particle_velocity, 24 * n);
  }
  if (summary) add(m, msg->summary, summary_bytes);
  return WINNOW_OK;
}

int winnow_wire_encode_empty(uint16_t type, int64_t step, winnow_wire_message* m) {
  /* Only OUTPUT and END have empty payloads (docs/protocol.md). */
  if (type != WINNOW_MSG_OUTPUT && type != WINNOW_MSG_END) return WINNOW_ERR_ARGUMENT;
  begin(m, type, 0, step, 0, 0);
  return WINNOW_OK;
}

int winnow_wire_encode_error(const winnow_msg_error* msg, winnow_wire_message* m) {
  uint8_t* p;
  if (check_string(msg->text, msg->text_length, WINNOW_WIRE_MAX_TEXT, "ERROR text", NULL)) return WINNOW_ERR_ARGUMENT;
  p = begin(m, WINNOW_MSG_ERROR, 0, 0, (uint64_t)error_fixed + msg->text_length, error_fixed);
  put_u32(p + 0, msg->code);
  put_u32(p + 4, msg->text_length);
  add(m, msg->text, msg->text_length);
  return WINNOW_OK;
}

/* ---- decoders -------------------------------------------------------------- */

/* The arrays are read in place as doubles, so the buffer must be 8-aligned
 * (malloc's is); a misaligned one is the caller's bug, refused in words. */
static int check_aligned(const uint8_t* payload, uint64_t length, const char* type, winnow_wire_error* err) {
  if (length > 0 && !payload) return fail(err, WINNOW_ERR_ARGUMENT, "%s payload of %" PRIu64 " bytes is NULL", type, length);
  if (((uintptr_t)payload & 7u) != 0)
    return fail(err, WINNOW_ERR_ARGUMENT, "%s payload buffer is not 8-byte aligned", type);
  return WINNOW_OK;
}

static int check_fixed(uint64_t length, uint64_t fixed, const char* type, winnow_wire_error* err) {
  if (length < fixed)
    return fail(err, WINNOW_ERR_PROTOCOL, "%s payload is %" PRIu64 " bytes, shorter than its %" PRIu64 "-byte fixed part",
                type, length, fixed);
  return WINNOW_OK;
}

/* A string length read off the wire: within the protocol's bound. */
static int check_wire_string(uint32_t length, uint32_t max, const char* type, const char* what,
                             winnow_wire_error* err) {
  if (length > max)
    return fail(err, WINNOW_ERR_PROTOCOL, "%s %s length is %" PRIu32 " bytes, above the maximum of %" PRIu32, type,
                what, length, max);
  return WINNOW_OK;
}

/* The offset of the first byte of `s` that is not well-formed UTF-8
 * (RFC 3629: no overlong forms, no surrogates, nothing above U+10FFFF), or
 * -1 when all of it is. Names are UTF-8 (docs/protocol.md). */
static long utf8_error(const uint8_t* s, uint32_t n) {
  uint32_t i = 0;
  while (i < n) {
    const uint8_t c = s[i];
    uint32_t need, cp, k;
    if (c < 0x80) { ++i; continue; }
    if (c >= 0xC2 && c <= 0xDF) { need = 1; cp = c & 0x1Fu; }
    else if (c >= 0xE0 && c <= 0xEF) { need = 2; cp = c & 0x0Fu; }
    else if (c >= 0xF0 && c <= 0xF4) { need = 3; cp = c & 0x07u; }
    else return (long)i;
    if (n - i <= need) return (long)i;
    for (k = 1; k <= need; ++k) {
      if ((s[i + k] & 0xC0u) != 0x80u) return (long)i;
      cp = (cp << 6) | (s[i + k] & 0x3Fu);
    }
    if ((need == 2 && cp < 0x800u) || (need == 3 && cp < 0x10000u) || cp > 0x10FFFFu ||
        (cp >= 0xD800u && cp <= 0xDFFFu))
      return (long)i;
    i += need + 1;
  }
  return -1;
}

int winnow_wire_decode_hello(const uint8_t* payload, uint64_t length, winnow_msg_hello* out, winnow_wire_error* err) {
  uint32_t t, nm, reserved;
  int rc;
  if ((rc = check_aligned(payload, length, "HELLO", err)) || (rc = check_fixed(length, hello_fixed, "HELLO", err)))
    return rc;
  t = get_u32(payload + 12);
  nm = get_u32(payload + 16);
  reserved = get_u32(payload + 20);
  if (reserved != 0)
    return fail(err, WINNOW_ERR_PROTOCOL, "HELLO reserved field is 0x%08" PRIX32 ", must be 0", reserved);
  if ((rc = check_wire_string(t, WINNOW_WIRE_MAX_TOKEN, "HELLO", "token", err)) ||
      (rc = check_wire_string(nm, WINNOW_WIRE_MAX_NAME, "HELLO", "name", err)))
    return rc;
  if (length != (uint64_t)hello_fixed + t + nm)
    return fail(err, WINNOW_ERR_PROTOCOL,
                "HELLO payload is %" PRIu64 " bytes but 24 + %" PRIu32 " (token) + %" PRIu32 " (name) = %" PRIu64,
                length, t, nm, (uint64_t)hello_fixed + t + nm);
  out->capabilities = get_u32(payload + 0);
  out->part = get_u32(payload + 4);
  out->parts = get_u32(payload + 8);
  out->token_length = t;
  out->token = (const char*)payload + hello_fixed;
  if (utf8_error(payload + hello_fixed + t, nm) >= 0)
    return fail(err, WINNOW_ERR_PROTOCOL, "HELLO name is not UTF-8 (byte %ld of %" PRIu32 ")",
                utf8_error(payload + hello_fixed + t, nm), nm);
  out->name_length = nm;
  out->name = (const char*)payload + hello_fixed + t;
  return ok(err);
}

int winnow_wire_decode_welcome(const uint8_t* payload, uint64_t length, winnow_msg_welcome* out,
                               winnow_wire_error* err) {
  uint32_t nm;
  int rc;
  if ((rc = check_aligned(payload, length, "WELCOME", err)) ||
      (rc = check_fixed(length, welcome_fixed, "WELCOME", err)))
    return rc;
  nm = get_u32(payload + 4);
  if ((rc = check_wire_string(nm, WINNOW_WIRE_MAX_NAME, "WELCOME", "name", err))) return rc;
  if (length != (uint64_t)welcome_fixed + nm)
    return fail(err, WINNOW_ERR_PROTOCOL, "WELCOME payload is %" PRIu64 " bytes but 8 + %" PRIu32 " (name) = %" PRIu64,
                length, nm, (uint64_t)welcome_fixed + nm);
  if (utf8_error(payload + welcome_fixed, nm) >= 0)
    return fail(err, WINNOW_ERR_PROTOCOL, "WELCOME name is not UTF-8 (byte %ld of %" PRIu32 ")",
                utf8_error(payload + welcome_fixed, nm), nm);
  out->capabilities = get_u32(payload + 0);
  out->name_length = nm;
  out->name = (const char*)payload + welcome_fixed;
  return ok(err);
}

/* The cell count at offset 0 of MESH, FIELDS and RESULTS: checked against
 * max_cells, then the payload length against the exact size it implies. */
static int check_cells(const uint8_t* payload, uint64_t length, uint64_t fixed, uint64_t per_cell, uint64_t max_cells,
                       const char* type, uint64_t* cells, winnow_wire_error* err) {
  uint64_t n, size;
  int rc;
  if ((rc = check_aligned(payload, length, type, err)) || (rc = check_fixed(length, fixed, type, err))) return rc;
  n = get_u64(payload);
  if (n > max_cells)
    return fail(err, WINNOW_ERR_TOO_LARGE, "%s announces %" PRIu64 " cells, above the maximum of %" PRIu64, type, n,
                max_cells);
  size = checked_size(fixed, per_cell, n);
  if (size == UINT64_MAX)
    return fail(err, WINNOW_ERR_PROTOCOL, "%s announces %" PRIu64 " cells, whose size overflows 64 bits", type, n);
  if (length != size)
    return fail(err, WINNOW_ERR_PROTOCOL,
                "%s payload is %" PRIu64 " bytes but %" PRIu64 " + %" PRIu64 " x %" PRIu64 " = %" PRIu64 " for %" PRIu64
                " cells",
                type, length, fixed, per_cell, n, size, n);
  *cells = n;
  return WINNOW_OK;
}

/* A view of the doubles at byte `offset` of an (8-aligned) payload. */
static const double* at(const uint8_t* payload, uint64_t offset) {
  return (const double*)(const void*)(payload + offset);
}

int winnow_wire_decode_mesh(const uint8_t* payload, uint64_t length, uint64_t max_cells, winnow_msg_mesh* out,
                            winnow_wire_error* err) {
  uint64_t n = 0;
  int rc = check_cells(payload, length, mesh_fixed, 32, max_cells, "MESH", &n, err);
  if (rc) return rc;
  out->cells = n;
  out->time_step = get_f64(payload + 8);
  out->start_time = get_f64(payload + 16);
  out->centres = at(payload, 24);
  out->volumes = at(payload, 24 + 24 * n);
  return ok(err);
}

int winnow_wire_decode_fields(const uint8_t* payload, uint64_t length, uint64_t max_cells, winnow_msg_fields* out,
                              winnow_wire_error* err) {
  uint64_t n = 0;
  int rc = check_cells(payload, length, fields_fixed, 120, max_cells, "FIELDS", &n, err);
  if (rc) return rc;
  out->cells = n;
  out->density = get_f64(payload + 8);
  out->viscosity = get_f64(payload + 16);
  out->time_step = get_f64(payload + 24);
  out->velocity = at(payload, 32);
  out->velocity_gradient = at(payload, 32 + 24 * n);
  out->pressure_gradient = at(payload, 32 + 96 * n);
  return ok(err);
}

int winnow_wire_decode_results(const uint8_t* payload, uint64_t length, uint32_t flags, uint64_t max_cells,
                               winnow_msg_results* out, winnow_wire_error* err) {
  const uint32_t known = WINNOW_RESULTS_FLAG_IMPLICIT_DRAG | WINNOW_RESULTS_FLAG_DEM_SUMMARY;
  int drag = (flags & WINNOW_RESULTS_FLAG_IMPLICIT_DRAG) != 0, summary = (flags & WINNOW_RESULTS_FLAG_DEM_SUMMARY) != 0;
  uint64_t n = 0;
  int rc;
  if (flags & ~known)
    return fail(err, WINNOW_ERR_PROTOCOL,
                "RESULTS flags 0x%08" PRIX32 " have bits other than IMPLICIT_DRAG and DEM_SUMMARY set", flags);
  /* The summary is a fixed-size tail: counted with the fixed part. */
  rc = check_cells(payload, length, results_fixed + (summary ? summary_bytes : 0), drag ? 64 : 32, max_cells,
                   drag ? (summary ? "RESULTS (with implicit drag and DEM summary)" : "RESULTS (with implicit drag)")
                        : (summary ? "RESULTS (with DEM summary)" : "RESULTS"),
                   &n, err);
  if (rc) return rc;
  out->cells = n;
  out->time = get_f64(payload + 8);
  out->implicit_drag = drag;
  out->void_fraction = at(payload, 16);
  out->source = at(payload, 16 + 8 * n);
  out->drag_coefficient = drag ? at(payload, 16 + 32 * n) : NULL;
  out->particle_velocity = drag ? at(payload, 16 + 40 * n) : NULL;
  out->dem_summary = summary;
  out->summary = summary ? at(payload, 16 + (drag ? 64 : 32) * n) : NULL;
  return ok(err);
}

int winnow_wire_decode_error(const uint8_t* payload, uint64_t length, winnow_msg_error* out, winnow_wire_error* err) {
  uint32_t m;
  int rc;
  if ((rc = check_aligned(payload, length, "ERROR", err)) || (rc = check_fixed(length, error_fixed, "ERROR", err)))
    return rc;
  m = get_u32(payload + 4);
  if ((rc = check_wire_string(m, WINNOW_WIRE_MAX_TEXT, "ERROR", "text", err))) return rc;
  if (length != (uint64_t)error_fixed + m)
    return fail(err, WINNOW_ERR_PROTOCOL, "ERROR payload is %" PRIu64 " bytes but 8 + %" PRIu32 " (text) = %" PRIu64,
                length, m, (uint64_t)error_fixed + m);
  out->code = get_u32(payload + 0);
  out->text_length = m;
  out->text = (const char*)payload + error_fixed;
  return ok(err);
}
