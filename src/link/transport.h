/*
 * Stream transports for the coupling link (docs/protocol.md, "Transport"):
 * TCP over IPv4/IPv6 and Unix-domain sockets, POSIX only, in C so the
 * client library carries no dependency. Every blocking wait is bounded by a
 * timeout (poll); sends never raise SIGPIPE (MSG_NOSIGNAL).
 */
#ifndef WINNOW_PROTOCOL_TRANSPORT_H
#define WINNOW_PROTOCOL_TRANSPORT_H

#include <stddef.h>
#include <stdint.h>

#include "link/wire.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A parsed address: "tcp://HOST:PORT", "HOST:PORT", "tcp://[V6]:PORT",
 * "unix:PATH". */
typedef struct winnow_address {
  int is_unix;
  char host[256]; /* without brackets; or the socket path */
  int port;       /* TCP only; 0 = pick a free one (listen only) */
} winnow_address;

/* WINNOW_OK or WINNOW_ERR_ARGUMENT with err saying what is wrong. */
int winnow_parse_address(const char* text, winnow_address* out, winnow_wire_error* err);
/* True for 127.0.0.0/8, ::1, "localhost" and Unix sockets. */
int winnow_address_is_loopback(const winnow_address* a);

typedef struct winnow_listener {
  int fd;
  winnow_address address; /* as bound: the real port when 0 was asked */
  char text[300];         /* the bound address written back, e.g. "tcp://127.0.0.1:41234" */
} winnow_listener;

/* Binds and listens (SO_REUSEADDR; a Unix socket path left by a dead server
 * is removed first if nothing answers on it). WINNOW_ERR_CONNECT on failure. */
int winnow_listen(const char* address, winnow_listener* out, winnow_wire_error* err);
/* Waits up to timeout_seconds for a connection; *fd the connected socket.
 * WINNOW_ERR_TIMEOUT when none came. */
int winnow_accept(winnow_listener* l, double timeout_seconds, int* fd, winnow_wire_error* err);
/* Closes the listener (and unlinks its Unix socket file). */
void winnow_listener_close(winnow_listener* l);

/* Connects with a timeout (non-blocking connect + poll), trying every
 * address the name resolves to. WINNOW_ERR_CONNECT / _TIMEOUT. */
int winnow_dial(const char* address, double timeout_seconds, int* fd, winnow_wire_error* err);

/* Sends every segment of `m` (sendmsg with an iovec, resumed after partial
 * writes), each wait bounded by timeout_seconds. WINNOW_ERR_CLOSED when the
 * peer has gone, _TIMEOUT, _IO. */
int winnow_send_message(int fd, const winnow_wire_message* m, double timeout_seconds, winnow_wire_error* err);

/* Receives one message: the header (decoded and checked against
 * max_payload before anything is allocated), then the payload into a
 * malloc'd buffer that the caller frees (NULL when length is 0). Each wait
 * is bounded by timeout_seconds. Returns the header's decode status, or
 * WINNOW_ERR_CLOSED (the peer closed: cleanly before a header, or mid-
 * message, which err says), _TIMEOUT, _IO, _MEMORY. */
int winnow_receive_message(int fd, uint64_t max_payload, double timeout_seconds, winnow_wire_header* h,
                           uint8_t** payload, winnow_wire_error* err);
/* The same into a buffer the caller keeps across messages: *buffer (NULL or
 * malloc'd, *capacity bytes) is replaced by a larger one when a payload does
 * not fit, so that a client receiving one RESULTS per step allocates once.
 * The payload starts at *buffer (8-byte aligned); the caller frees *buffer,
 * also after a failure. */
int winnow_receive_message_into(int fd, uint64_t max_payload, double timeout_seconds, winnow_wire_header* h,
                                uint8_t** buffer, size_t* capacity, winnow_wire_error* err);

/* Waits up to timeout_seconds for fd to have something to read (or to be
 * hung up: the receive that follows says how). WINNOW_OK, _TIMEOUT, _IO.
 * Lets a caller tell the time it waited for the peer from the time the
 * message took to arrive. */
int winnow_wait_readable(int fd, double timeout_seconds, winnow_wire_error* err);

/* A monotonic clock, seconds (for timing the conversation). */
double winnow_monotonic_seconds(void);

void winnow_socket_close(int fd);

#ifdef __cplusplus
}
#endif

#endif /* WINNOW_PROTOCOL_TRANSPORT_H */
