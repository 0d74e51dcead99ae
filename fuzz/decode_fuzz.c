/*
 * libFuzzer target for the decoders of docs/protocol.md: arbitrary bytes go
 * to winnow_wire_decode_header() and, when they hold exactly the payload the
 * header announces, to the decoder of that type. Every element a decoder
 * hands back is read, so that AddressSanitizer sees any view that reaches
 * past the payload; every accepted message is encoded again and must give
 * back the same bytes (decode and encode agree on the layout). Address
 * parsing gets the same bytes as text.
 *
 * Build and run: fuzz/run_fuzz.sh (clang -fsanitize=fuzzer,address,undefined).
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "link/transport.h"
#include "link/wire.h"

#define MAX_PAYLOAD (1u << 20)
#define MAX_CELLS 4096u

static volatile double sink_d;
static volatile unsigned sink_u;

static void touch_doubles(const double* a, uint64_t count) {
  double s = 0;
  uint64_t i;
  for (i = 0; i < count; ++i) s += a[i];
  sink_d = s;
}

static void touch_bytes(const char* s, uint32_t length) {
  unsigned h = 0;
  uint32_t i;
  for (i = 0; i < length; ++i) h = h * 31u + (unsigned char)s[i];
  sink_u = h;
}

/* The re-encoded message must equal the input byte for byte. */
static void same_bytes(const winnow_wire_message* m, const uint8_t* data, size_t size) {
  size_t at = 0;
  int i;
  if (m->total != size) abort();
  for (i = 0; i < m->segments; ++i) {
    if (at + m->segment[i].size > size || memcmp(data + at, m->segment[i].data, m->segment[i].size) != 0) abort();
    at += m->segment[i].size;
  }
  if (at != size) abort();
}

static void fuzz_payload(const winnow_wire_header* h, const uint8_t* p, const uint8_t* data, size_t size) {
  winnow_wire_error err;
  winnow_wire_message m;
  int rc = -1;
  switch (h->type) {
    case WINNOW_MSG_HELLO: {
      winnow_msg_hello x;
      if (winnow_wire_decode_hello(p, h->length, &x, &err) != WINNOW_OK) return;
      touch_bytes(x.token, x.token_length);
      touch_bytes(x.name, x.name_length);
      rc = winnow_wire_encode_hello(&x, &m);
      break;
    }
    case WINNOW_MSG_WELCOME: {
      winnow_msg_welcome x;
      if (winnow_wire_decode_welcome(p, h->length, &x, &err) != WINNOW_OK) return;
      touch_bytes(x.name, x.name_length);
      rc = winnow_wire_encode_welcome(&x, &m);
      break;
    }
    case WINNOW_MSG_MESH: {
      winnow_msg_mesh x;
      if (winnow_wire_decode_mesh(p, h->length, MAX_CELLS, &x, &err) != WINNOW_OK) return;
      touch_doubles(x.centres, 3 * x.cells);
      touch_doubles(x.volumes, x.cells);
      rc = winnow_wire_encode_mesh(h->step, &x, &m);
      break;
    }
    case WINNOW_MSG_FIELDS: {
      winnow_msg_fields x;
      if (winnow_wire_decode_fields(p, h->length, MAX_CELLS, &x, &err) != WINNOW_OK) return;
      touch_doubles(x.velocity, 3 * x.cells);
      touch_doubles(x.velocity_gradient, 9 * x.cells);
      touch_doubles(x.pressure_gradient, 3 * x.cells);
      rc = winnow_wire_encode_fields(h->step, &x, &m);
      break;
    }
    case WINNOW_MSG_RESULTS: {
      winnow_msg_results x;
      if (winnow_wire_decode_results(p, h->length, h->flags, MAX_CELLS, &x, &err) != WINNOW_OK) return;
      touch_doubles(x.void_fraction, x.cells);
      touch_doubles(x.source, 3 * x.cells);
      if (x.implicit_drag) {
        touch_doubles(x.drag_coefficient, x.cells);
        touch_doubles(x.particle_velocity, 3 * x.cells);
      }
      if (x.dem_summary) touch_doubles(x.summary, WINNOW_DEM_SUMMARY_VALUES);
      rc = winnow_wire_encode_results(h->step, &x, &m);
      break;
    }
    case WINNOW_MSG_ERROR: {
      winnow_msg_error x;
      if (winnow_wire_decode_error(p, h->length, &x, &err) != WINNOW_OK) return;
      touch_bytes(x.text, x.text_length);
      rc = winnow_wire_encode_error(&x, &m);
      break;
    }
    default: /* OUTPUT, END: empty payloads */
      if (h->length != 0) return;
      rc = winnow_wire_encode_empty(h->type, h->step, &m);
      break;
  }
  if (rc != WINNOW_OK) abort(); /* what decodes must encode */
  /* The header's step is 0 for HELLO, WELCOME, ERROR in the encoders. */
  if ((h->type == WINNOW_MSG_HELLO || h->type == WINNOW_MSG_WELCOME || h->type == WINNOW_MSG_ERROR) && h->step != 0)
    return;
  same_bytes(&m, data, size);
}

static void fuzz_address(const uint8_t* data, size_t size) {
  char text[512];
  winnow_address a;
  winnow_wire_error err;
  if (size >= sizeof text) return;
  memcpy(text, data, size);
  text[size] = '\0';
  if (winnow_parse_address(text, &a, &err) == WINNOW_OK) sink_u = (unsigned)winnow_address_is_loopback(&a);
}

int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  winnow_wire_header h;
  winnow_wire_error err;
  uint8_t* payload;
  fuzz_address(data, size);
  if (size < WINNOW_WIRE_HEADER_SIZE) return 0;
  if (winnow_wire_decode_header(data, MAX_PAYLOAD, &h, &err) != WINNOW_OK) return 0;
  if (h.length != size - WINNOW_WIRE_HEADER_SIZE) return 0;
  /* An exact-size heap copy: ASan flags a read one byte past its end. */
  payload = (uint8_t*)malloc(h.length ? (size_t)h.length : 1);
  if (!payload) return 0;
  memcpy(payload, data + WINNOW_WIRE_HEADER_SIZE, (size_t)h.length);
  fuzz_payload(&h, payload, data, size);
  free(payload);
  return 0;
}
