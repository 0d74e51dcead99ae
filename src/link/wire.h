/*
 * The wire format of docs/protocol.md: header and payload encoding and
 * decoding, in C so that the server (C++) and the C client library share one
 * implementation. Little-endian hosts only (checked at compile time): the
 * float64 arrays then go on the wire as they lie in memory.
 *
 * Decoding never trusts a length: winnow_wire_decode_header() checks the
 * announced payload length against the caller's maximum before anything is
 * allocated, and each winnow_wire_decode_*() checks the payload length
 * against the exact size its counts imply. Decoded messages are views into
 * the payload buffer (8-byte aligned, as malloc returns it): no copies.
 */
#ifndef WINNOW_PROTOCOL_WIRE_H
#define WINNOW_PROTOCOL_WIRE_H

#include <stddef.h>
#include <stdint.h>

#include "winnow/client.h" /* winnow_status, WINNOW_PROTOCOL_VERSION, WINNOW_CAP_* */

#ifdef __cplusplus
extern "C" {
#endif

#define WINNOW_WIRE_HEADER_SIZE 32
#define WINNOW_WIRE_MAX_TOKEN 1024u
#define WINNOW_WIRE_MAX_NAME 256u
#define WINNOW_WIRE_MAX_TEXT 4096u
#define WINNOW_RESULTS_FLAG_IMPLICIT_DRAG 1u
#define WINNOW_RESULTS_FLAG_DEM_SUMMARY 2u

typedef enum winnow_message_type {
  WINNOW_MSG_HELLO = 1,
  WINNOW_MSG_WELCOME = 2,
  WINNOW_MSG_MESH = 3,
  WINNOW_MSG_FIELDS = 4,
  WINNOW_MSG_RESULTS = 5,
  WINNOW_MSG_OUTPUT = 6,
  WINNOW_MSG_END = 7,
  WINNOW_MSG_ERROR = 8
} winnow_message_type;

/* "HELLO", ...; "unknown" for anything else. */
const char* winnow_message_name(uint32_t type);

typedef struct winnow_wire_header {
  uint16_t version;
  uint16_t type;
  uint32_t flags;
  uint64_t length; /* payload bytes */
  int64_t step;
} winnow_wire_header;

/* A message's text for errors: up to sizeof text - 1 bytes, always NUL-terminated. */
typedef struct winnow_wire_error {
  char text[512];
} winnow_wire_error;

void winnow_wire_encode_header(const winnow_wire_header* h, uint8_t out[WINNOW_WIRE_HEADER_SIZE]);
/* Checks magic, version (== WINNOW_PROTOCOL_VERSION), type (1..8), the
 * reserved field, length <= max_payload and the flags a type allows.
 * Returns WINNOW_OK, or WINNOW_ERR_PROTOCOL / _VERSION / _TOO_LARGE with
 * err->text saying which field was wrong and its value. On a version
 * mismatch *h is still filled (the server answers in words). */
int winnow_wire_decode_header(const uint8_t in[WINNOW_WIRE_HEADER_SIZE], uint64_t max_payload,
                              winnow_wire_header* h, winnow_wire_error* err);

/* Decoded (or to-be-encoded) payloads. Pointers are views. */
typedef struct winnow_msg_hello {
  uint32_t capabilities, part, parts;
  const char* token;
  uint32_t token_length;
  const char* name;
  uint32_t name_length;
} winnow_msg_hello;

typedef struct winnow_msg_welcome {
  uint32_t capabilities;
  const char* name;
  uint32_t name_length;
} winnow_msg_welcome;

typedef struct winnow_msg_mesh {
  uint64_t cells;
  double time_step, start_time;
  const double* centres; /* 3 n */
  const double* volumes; /* n */
} winnow_msg_mesh;

typedef struct winnow_msg_fields {
  uint64_t cells;
  double density, viscosity, time_step;
  const double* velocity;          /* 3 n */
  const double* velocity_gradient; /* 9 n */
  const double* pressure_gradient; /* 3 n */
} winnow_msg_fields;

typedef struct winnow_msg_results {
  uint64_t cells;
  double time;
  int implicit_drag; /* the two last arrays are present (flag bit 0) */
  const double* void_fraction;     /* n */
  const double* source;            /* 3 n */
  const double* drag_coefficient;  /* n, or NULL */
  const double* particle_velocity; /* 3 n, or NULL */
  int dem_summary;                 /* WINNOW_DEM_SUMMARY_VALUES values follow the arrays (flag bit 1) */
  const double* summary;           /* or NULL */
} winnow_msg_results;

typedef struct winnow_msg_error {
  uint32_t code;
  const char* text;
  uint32_t text_length;
} winnow_msg_error;

/* Exact payload sizes (docs/protocol.md); UINT64_MAX on overflow. */
uint64_t winnow_wire_mesh_size(uint64_t cells);
uint64_t winnow_wire_fields_size(uint64_t cells);
uint64_t winnow_wire_results_size(uint64_t cells, int implicit_drag); /* without the DEM summary */

/* An outgoing message as a list of byte ranges (header, scalar prefix,
 * then the caller's arrays untouched), for one gathered send. */
#define WINNOW_WIRE_MAX_SEGMENTS 8
typedef struct winnow_wire_segment {
  const void* data;
  size_t size;
} winnow_wire_segment;

typedef struct winnow_wire_message {
  uint8_t prefix[WINNOW_WIRE_HEADER_SIZE + 64]; /* header + scalar fields */
  winnow_wire_segment segment[WINNOW_WIRE_MAX_SEGMENTS];
  int segments;
  uint64_t total; /* bytes in all segments */
} winnow_wire_message;

/* Encoders fill `m` (which must outlive the send, as must the arrays it
 * points into). They return WINNOW_ERR_ARGUMENT for lengths above the
 * protocol's limits (token, name, text) and NULL arrays, else WINNOW_OK. */
int winnow_wire_encode_hello(const winnow_msg_hello* msg, winnow_wire_message* m);
int winnow_wire_encode_welcome(const winnow_msg_welcome* msg, winnow_wire_message* m);
int winnow_wire_encode_mesh(int64_t step, const winnow_msg_mesh* msg, winnow_wire_message* m);
int winnow_wire_encode_fields(int64_t step, const winnow_msg_fields* msg, winnow_wire_message* m);
int winnow_wire_encode_results(int64_t step, const winnow_msg_results* msg, winnow_wire_message* m);
int winnow_wire_encode_empty(uint16_t type, int64_t step, winnow_wire_message* m); /* OUTPUT, END */
int winnow_wire_encode_error(const winnow_msg_error* msg, winnow_wire_message* m);

/* Decoders: `payload` of `length` bytes (8-byte aligned) as announced by a
 * header already decoded (for RESULTS pass the header's flags). Return
 * WINNOW_OK, WINNOW_ERR_PROTOCOL (length does not match the counts, string
 * longer than allowed, reserved field non-zero) or WINNOW_ERR_TOO_LARGE
 * (cells above max_cells), with err->text saying which. */
int winnow_wire_decode_hello(const uint8_t* payload, uint64_t length, winnow_msg_hello* out, winnow_wire_error* err);
int winnow_wire_decode_welcome(const uint8_t* payload, uint64_t length, winnow_msg_welcome* out,
                               winnow_wire_error* err);
int winnow_wire_decode_mesh(const uint8_t* payload, uint64_t length, uint64_t max_cells, winnow_msg_mesh* out,
                            winnow_wire_error* err);
int winnow_wire_decode_fields(const uint8_t* payload, uint64_t length, uint64_t max_cells, winnow_msg_fields* out,
                              winnow_wire_error* err);
int winnow_wire_decode_results(const uint8_t* payload, uint64_t length, uint32_t flags, uint64_t max_cells,
                               winnow_msg_results* out, winnow_wire_error* err);
int winnow_wire_decode_error(const uint8_t* payload, uint64_t length, winnow_msg_error* out, winnow_wire_error* err);

#ifdef __cplusplus
}
#endif

#endif /* WINNOW_PROTOCOL_WIRE_H */
