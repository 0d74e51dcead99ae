/*
 * Stream transports of docs/protocol.md ("Transport"): TCP over IPv4/IPv6
 * and Unix-domain sockets. Every wait is a poll() with a timeout and every
 * recv/send is non-blocking (MSG_DONTWAIT), so no call can hang on a peer
 * that stopped talking, whatever blocking mode the descriptor is in.
 */
#define _GNU_SOURCE /* accept4, SOCK_CLOEXEC, MSG_NOSIGNAL on glibc */
#include "link/transport.h"

#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <limits.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <sys/un.h>
#include <arpa/inet.h>
#include <time.h>
#include <unistd.h>

#ifndef MSG_NOSIGNAL /* macOS: SO_NOSIGPIPE on the socket does the same job */
#define MSG_NOSIGNAL 0
#endif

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

/* ---- addresses (docs/protocol.md, "Transport") ----------------------------- */

/* PORT: decimal digits only, 0..65535. */
static int parse_port(const char* s, const char* text, int* port, winnow_wire_error* err) {
  long v = 0;
  const char* p;
  if (!*s) return fail(err, WINNOW_ERR_ARGUMENT, "address \"%s\" has no port after the ':'", text);
  for (p = s; *p; ++p) {
    if (!isdigit((unsigned char)*p) || p - s >= 5)
      return fail(err, WINNOW_ERR_ARGUMENT, "address \"%s\": port \"%s\" is not a number from 0 to 65535", text, s);
    v = v * 10 + (*p - '0');
  }
  if (v > 65535)
    return fail(err, WINNOW_ERR_ARGUMENT, "address \"%s\": port %ld is above 65535", text, v);
  *port = (int)v;
  return WINNOW_OK;
}

static int copy_host(winnow_address* out, const char* host, size_t length, const char* text, winnow_wire_error* err) {
  if (length == 0) return fail(err, WINNOW_ERR_ARGUMENT, "address \"%s\" has no host before the port", text);
  if (length >= sizeof out->host)
    return fail(err, WINNOW_ERR_ARGUMENT, "address \"%s\": host is %zu bytes, above the limit of %zu", text, length,
                sizeof out->host - 1);
  memcpy(out->host, host, length);
  out->host[length] = '\0';
  return WINNOW_OK;
}

static int parse_unix(const char* path, const char* text, winnow_address* out, winnow_wire_error* err) {
  struct sockaddr_un sa;
  size_t length = strlen(path);
  if (length == 0) return fail(err, WINNOW_ERR_ARGUMENT, "address \"%s\" has no socket path after \"unix:\"", text);
  /* sun_path holds the path and its NUL; a longer one cannot be bound. */
  if (length >= sizeof sa.sun_path)
    return fail(err, WINNOW_ERR_ARGUMENT, "address \"%s\": a Unix socket path may have at most %zu bytes, this has %zu",
                text, sizeof sa.sun_path - 1, length);
  out->is_unix = 1;
  out->port = 0;
  memcpy(out->host, path, length + 1);
  return WINNOW_OK;
}

/* HOST:PORT or [V6]:PORT, after any "tcp://". */
static int parse_tcp(const char* s, const char* text, winnow_address* out, winnow_wire_error* err) {
  const char *host = s, *colon;
  size_t length;
  int rc;
  if (*s == '[') {
    const char* close = strchr(s, ']');
    if (!close) return fail(err, WINNOW_ERR_ARGUMENT, "address \"%s\": '[' without a closing ']'", text);
    if (close[1] != ':')
      return fail(err, WINNOW_ERR_ARGUMENT, "address \"%s\": expected ':PORT' after the bracketed host", text);
    host = s + 1;
    length = (size_t)(close - host);
    colon = close + 1;
  } else {
    colon = strrchr(s, ':');
    if (!colon) return fail(err, WINNOW_ERR_ARGUMENT, "address \"%s\" has no ':PORT' (expected tcp://HOST:PORT or unix:PATH)", text);
    length = (size_t)(colon - s);
    if (memchr(s, ':', length))
      return fail(err, WINNOW_ERR_ARGUMENT, "address \"%s\": write an IPv6 address in brackets, tcp://[ADDR]:PORT", text);
  }
  if ((rc = copy_host(out, host, length, text, err)) || (rc = parse_port(colon + 1, text, &out->port, err))) return rc;
  out->is_unix = 0;
  return WINNOW_OK;
}

int winnow_parse_address(const char* text, winnow_address* out, winnow_wire_error* err) {
  const char* scheme_end;
  int rc;
  if (!text || !*text) return fail(err, WINNOW_ERR_ARGUMENT, "empty address (expected tcp://HOST:PORT or unix:PATH)");
  memset(out, 0, sizeof *out);
  if (strncmp(text, "unix:", 5) == 0) {
    rc = parse_unix(text + 5, text, out, err);
    return rc ? rc : ok(err);
  }
  scheme_end = strstr(text, "://");
  if (scheme_end && strncmp(text, "tcp://", 6) != 0)
    return fail(err, WINNOW_ERR_ARGUMENT, "address \"%s\": unknown scheme \"%.*s\" (known: tcp://, unix:)", text,
                (int)(scheme_end - text), text);
  rc = parse_tcp(scheme_end ? text + 6 : text, text, out, err);
  return rc ? rc : ok(err);
}

int winnow_address_is_loopback(const winnow_address* a) {
  struct in_addr v4;
  struct in6_addr v6;
  if (a->is_unix) return 1;
  if (strcasecmp(a->host, "localhost") == 0) return 1;
  if (inet_pton(AF_INET, a->host, &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  if (inet_pton(AF_INET6, a->host, &v6) == 1)
    return IN6_IS_ADDR_LOOPBACK(&v6) || (IN6_IS_ADDR_V4MAPPED(&v6) && v6.s6_addr[12] == 127);
  return 0; /* a name other than localhost: not known without resolving it */
}

/* ---- time and waiting ------------------------------------------------------ */

static double now_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Milliseconds for poll(): rounded up so that a short timeout still waits,
 * clamped to what an int holds; NaN and negatives mean no wait. */
static int poll_ms(double seconds) {
  double ms = seconds * 1000.0;
  int whole;
  if (!(ms > 0)) return 0;
  if (ms >= (double)INT_MAX) return INT_MAX;
  whole = (int)ms;
  return whole < ms ? whole + 1 : whole; /* ceil without libm */
}

/* Waits until fd is ready for `events` or the deadline passes; EINTR restarts
 * the wait for the time left. WINNOW_OK (ready, or hung up: the recv/send
 * that follows says how), WINNOW_ERR_TIMEOUT, WINNOW_ERR_IO. */
static int wait_until(int fd, short events, double deadline, winnow_wire_error* err) {
  for (;;) {
    struct pollfd p;
    int n;
    p.fd = fd;
    p.events = events;
    p.revents = 0;
    n = poll(&p, 1, poll_ms(deadline - now_seconds()));
    if (n > 0) {
      if (p.revents & POLLNVAL) return fail(err, WINNOW_ERR_IO, "descriptor %d is not an open socket", fd);
      return WINNOW_OK;
    }
    if (n == 0) {
      if (now_seconds() >= deadline) return WINNOW_ERR_TIMEOUT;
      continue; /* woke a little early (rounding): wait out the rest */
    }
    if (errno != EINTR) return fail(err, WINNOW_ERR_IO, "poll: %s", strerror(errno));
  }
}

int winnow_wait_readable(int fd, double timeout_seconds, winnow_wire_error* err) {
  int rc = wait_until(fd, POLLIN, now_seconds() + timeout_seconds, err);
  return rc == WINNOW_OK ? ok(err) : rc;
}

double winnow_monotonic_seconds(void) { return now_seconds(); }

static void set_nodelay(int fd) {
  /* Each step is one small request and one reply: Nagle would add latency. */
  int one = 1;
  setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
}

static void set_nosigpipe(int fd) {
#ifdef SO_NOSIGPIPE
  int one = 1;
  setsockopt(fd, SOL_SOCKET, SO_NOSIGPIPE, &one, sizeof one);
#else
  (void)fd;
#endif
}

static int set_nonblocking(int fd, int on) {
  int flags = fcntl(fd, F_GETFL);
  if (flags < 0) return -1;
  flags = on ? (flags | O_NONBLOCK) : (flags & ~O_NONBLOCK);
  return fcntl(fd, F_SETFL, flags);
}

/* ---- listening ------------------------------------------------------------- */

static void unix_sockaddr(const char* path, struct sockaddr_un* sa) {
  memset(sa, 0, sizeof *sa);
  sa->sun_family = AF_UNIX;
  memcpy(sa->sun_path, path, strlen(path) + 1); /* length checked by the parser */
}

/* True when a server is accepting on the Unix socket at `path` right now. */
static int unix_socket_answers(const char* path) {
  struct sockaddr_un sa;
  /* Non-blocking: a live server with a full backlog answers EAGAIN at once
   * instead of making us wait, and still counts as live. */
  int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0), answers;
  if (fd < 0) return 0;
  unix_sockaddr(path, &sa);
  answers = connect(fd, (struct sockaddr*)&sa, sizeof sa) == 0 || errno != ECONNREFUSED;
  close(fd);
  return answers;
}

/* A path in use: removed only when it is a socket nobody accepts on (a dead
 * server's), never a regular file or a live server's socket. */
static int remove_stale_socket(const char* path, winnow_wire_error* err) {
  struct stat st;
  if (lstat(path, &st) != 0 || !S_ISSOCK(st.st_mode))
    return fail(err, WINNOW_ERR_CONNECT, "cannot listen on unix:%s: the path exists and is not a socket", path);
  if (unix_socket_answers(path))
    return fail(err, WINNOW_ERR_CONNECT, "cannot listen on unix:%s: another server is listening there", path);
  if (unlink(path) != 0)
    return fail(err, WINNOW_ERR_CONNECT, "cannot remove the stale socket unix:%s: %s", path, strerror(errno));
  return WINNOW_OK;
}

/* bind(), and on EADDRINUSE a second try once a stale socket is removed. */
static int bind_unix(int fd, const struct sockaddr_un* sa, const char* path, winnow_wire_error* err) {
  int rc;
  if (bind(fd, (const struct sockaddr*)sa, sizeof *sa) == 0) return WINNOW_OK;
  if (errno != EADDRINUSE) return fail(err, WINNOW_ERR_CONNECT, "cannot listen on unix:%s: %s", path, strerror(errno));
  if ((rc = remove_stale_socket(path, err))) return rc;
  if (bind(fd, (const struct sockaddr*)sa, sizeof *sa) == 0) return WINNOW_OK;
  return fail(err, WINNOW_ERR_CONNECT, "cannot listen on unix:%s: %s", path, strerror(errno));
}

static int listen_unix(winnow_listener* l, winnow_wire_error* err) {
  const char* path = l->address.host;
  struct sockaddr_un sa;
  int rc, fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) return fail(err, WINNOW_ERR_CONNECT, "socket(AF_UNIX): %s", strerror(errno));
  unix_sockaddr(path, &sa);
  rc = bind_unix(fd, &sa, path, err);
  if (rc == WINNOW_OK && listen(fd, 16) != 0) {
    rc = fail(err, WINNOW_ERR_CONNECT, "cannot listen on unix:%s: %s", path, strerror(errno));
    unlink(path);
  }
  if (rc) {
    close(fd);
    return rc;
  }
  l->fd = fd;
  snprintf(l->text, sizeof l->text, "unix:%s", path);
  return WINNOW_OK;
}

/* Writes the bound address (with the port the kernel picked for port 0) back
 * into l->address and l->text. */
static int read_back_bound(winnow_listener* l, winnow_wire_error* err) {
  struct sockaddr_storage ss;
  socklen_t len = sizeof ss;
  char host[INET6_ADDRSTRLEN + 16], port[16]; /* room for an IPv6 scope (%lo) */
  int rc;
  if (getsockname(l->fd, (struct sockaddr*)&ss, &len) != 0)
    return fail(err, WINNOW_ERR_CONNECT, "cannot read back the address bound for %s: %s", l->text, strerror(errno));
  rc = getnameinfo((struct sockaddr*)&ss, len, host, sizeof host, port, sizeof port, NI_NUMERICHOST | NI_NUMERICSERV);
  if (rc != 0)
    return fail(err, WINNOW_ERR_CONNECT, "cannot read back the address bound for %s: %s", l->text, gai_strerror(rc));
  snprintf(l->address.host, sizeof l->address.host, "%s", host);
  l->address.port = atoi(port);
  if (ss.ss_family == AF_INET6)
    snprintf(l->text, sizeof l->text, "tcp://[%s]:%s", host, port);
  else
    snprintf(l->text, sizeof l->text, "tcp://%s:%s", host, port);
  return WINNOW_OK;
}

/* One candidate address of getaddrinfo: socket, SO_REUSEADDR, bind, listen.
 * The descriptor, or -1 with errno set. */
static int bind_one(const struct addrinfo* ai) {
  int one = 1, saved;
  int fd = socket(ai->ai_family, ai->ai_socktype | SOCK_CLOEXEC | SOCK_NONBLOCK, ai->ai_protocol);
  if (fd < 0) return -1;
  /* A restarted server must be able to rebind while old connections sit in
   * TIME_WAIT. */
  setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (bind(fd, ai->ai_addr, ai->ai_addrlen) == 0 && listen(fd, 16) == 0) return fd;
  saved = errno;
  close(fd);
  errno = saved;
  return -1;
}

static int listen_tcp(winnow_listener* l, winnow_wire_error* err) {
  struct addrinfo hints, *list, *ai;
  char port[16];
  int rc, last_errno = 0;
  memset(&hints, 0, sizeof hints);
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
  snprintf(port, sizeof port, "%d", l->address.port);
  if ((rc = getaddrinfo(l->address.host, port, &hints, &list)) != 0)
    return fail(err, WINNOW_ERR_CONNECT, "cannot listen on %s: cannot resolve \"%s\": %s", l->text,
                l->address.host, gai_strerror(rc));
  for (ai = list; ai && l->fd < 0; ai = ai->ai_next) {
    l->fd = bind_one(ai);
    if (l->fd < 0) last_errno = errno;
  }
  freeaddrinfo(list);
  if (l->fd < 0)
    return fail(err, WINNOW_ERR_CONNECT, "cannot listen on %s: %s", l->text, strerror(last_errno ? last_errno : EINVAL));
  if ((rc = read_back_bound(l, err))) {
    close(l->fd);
    l->fd = -1;
  }
  return rc;
}

int winnow_listen(const char* address, winnow_listener* out, winnow_wire_error* err) {
  winnow_wire_error perr;
  int rc;
  memset(out, 0, sizeof *out);
  out->fd = -1;
  if (winnow_parse_address(address, &out->address, &perr))
    return fail(err, WINNOW_ERR_CONNECT, "cannot listen: %s", perr.text);
  snprintf(out->text, sizeof out->text, "%s", address);
  rc = out->address.is_unix ? listen_unix(out, err) : listen_tcp(out, err);
  return rc ? rc : ok(err);
}

int winnow_accept(winnow_listener* l, double timeout_seconds, int* fd, winnow_wire_error* err) {
  double deadline = now_seconds() + timeout_seconds;
  *fd = -1;
  if (l->fd < 0) return fail(err, WINNOW_ERR_IO, "accept: the listener is closed");
  for (;;) {
    int rc = wait_until(l->fd, POLLIN, deadline, err), c;
    if (rc == WINNOW_ERR_TIMEOUT)
      return fail(err, rc, "no connection on %s within %g s", l->text, timeout_seconds);
    if (rc) return rc;
    c = accept4(l->fd, NULL, NULL, SOCK_CLOEXEC);
    if (c >= 0) {
      if (!l->address.is_unix) set_nodelay(c);
      set_nosigpipe(c);
      *fd = c;
      return ok(err);
    }
    /* The client may have given up between poll and accept: wait again. */
    if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR && errno != ECONNABORTED)
      return fail(err, WINNOW_ERR_IO, "accept on %s: %s", l->text, strerror(errno));
  }
}

void winnow_listener_close(winnow_listener* l) {
  if (!l || l->fd < 0) return;
  close(l->fd);
  l->fd = -1;
  if (l->address.is_unix) unlink(l->address.host);
}

/* ---- connecting ------------------------------------------------------------ */

/* Finishes a non-blocking connect: waits for writability, then reads the
 * outcome with SO_ERROR. 0, or an errno value (ETIMEDOUT for the deadline). */
static int finish_connect(int fd, int started, double deadline) {
  int so_error = 0;
  socklen_t len = sizeof so_error;
  if (started == 0) return 0;
  if (errno != EINPROGRESS && errno != EINTR) return errno;
  switch (wait_until(fd, POLLOUT, deadline, NULL)) {
    case WINNOW_OK: break;
    case WINNOW_ERR_TIMEOUT: return ETIMEDOUT;
    default: return EIO;
  }
  if (getsockopt(fd, SOL_SOCKET, SO_ERROR, &so_error, &len) != 0) return errno;
  return so_error;
}

/* Connects one socket address before the deadline; the (blocking again)
 * descriptor, or -1 with *error the errno value. */
static int connect_one(int family, int protocol, const struct sockaddr* sa, socklen_t len, double deadline,
                       int* error) {
  int fd = socket(family, SOCK_STREAM | SOCK_CLOEXEC, protocol);
  if (fd < 0) {
    *error = errno;
    return -1;
  }
  set_nonblocking(fd, 1);
  *error = finish_connect(fd, connect(fd, sa, len), deadline);
  /* A full Unix backlog answers EAGAIN at once: retry until the deadline. */
  while (*error == EAGAIN && family == AF_UNIX && now_seconds() < deadline) {
    struct timespec ms10 = {0, 10000000};
    nanosleep(&ms10, NULL);
    *error = finish_connect(fd, connect(fd, sa, len), deadline);
  }
  if (*error == EAGAIN && family == AF_UNIX) *error = ETIMEDOUT; /* still full at the deadline */
  if (*error) {
    close(fd);
    return -1;
  }
  set_nonblocking(fd, 0);
  if (family != AF_UNIX) set_nodelay(fd);
  set_nosigpipe(fd);
  return fd;
}

static int dial_result(int error, const char* address, double timeout_seconds, winnow_wire_error* err) {
  if (error == ETIMEDOUT)
    return fail(err, WINNOW_ERR_TIMEOUT, "cannot connect to %s: no answer within %g s", address, timeout_seconds);
  return fail(err, WINNOW_ERR_CONNECT, "cannot connect to %s: %s", address, strerror(error));
}

static int dial_unix(const winnow_address* a, const char* address, double timeout_seconds, double deadline, int* fd,
                     winnow_wire_error* err) {
  struct sockaddr_un sa;
  int error = 0;
  unix_sockaddr(a->host, &sa);
  *fd = connect_one(AF_UNIX, 0, (struct sockaddr*)&sa, sizeof sa, deadline, &error);
  return *fd >= 0 ? ok(err) : dial_result(error, address, timeout_seconds, err);
}

/* Tries every address the name resolves to (IPv6 and IPv4) in turn. */
static int dial_tcp(const winnow_address* a, const char* address, double timeout_seconds, double deadline, int* fd,
                    winnow_wire_error* err) {
  struct addrinfo hints, *list, *ai;
  char port[16];
  int rc, error = ECONNREFUSED;
  memset(&hints, 0, sizeof hints);
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_NUMERICSERV;
  snprintf(port, sizeof port, "%d", a->port);
  if ((rc = getaddrinfo(a->host, port, &hints, &list)) != 0)
    return fail(err, WINNOW_ERR_CONNECT, "cannot connect to %s: cannot resolve \"%s\": %s", address, a->host,
                gai_strerror(rc));
  for (ai = list; ai && *fd < 0; ai = ai->ai_next)
    *fd = connect_one(ai->ai_family, ai->ai_protocol, ai->ai_addr, ai->ai_addrlen, deadline, &error);
  freeaddrinfo(list);
  return *fd >= 0 ? ok(err) : dial_result(error, address, timeout_seconds, err);
}

int winnow_dial(const char* address, double timeout_seconds, int* fd, winnow_wire_error* err) {
  winnow_address a;
  double deadline = now_seconds() + timeout_seconds;
  winnow_wire_error perr;
  *fd = -1;
  if (winnow_parse_address(address, &a, &perr)) return fail(err, WINNOW_ERR_CONNECT, "cannot connect: %s", perr.text);
  if (!a.is_unix && a.port == 0)
    return fail(err, WINNOW_ERR_CONNECT, "cannot connect to %s: port 0 is only for listening", address);
  return a.is_unix ? dial_unix(&a, address, timeout_seconds, deadline, fd, err)
                   : dial_tcp(&a, address, timeout_seconds, deadline, fd, err);
}

/* ---- sending --------------------------------------------------------------- */

/* "FIELDS (step 3)", from the header at the start of an outgoing message. */
static void describe_outgoing(const winnow_wire_message* m, char* out, size_t size) {
  uint16_t type;
  int64_t step;
  memcpy(&type, m->prefix + 6, sizeof type);
  memcpy(&step, m->prefix + 24, sizeof step);
  snprintf(out, size, "%s (step %" PRId64 ")", winnow_message_name(type), step);
}

/* Drops `sent` bytes from the front of the iovec list (partial write). */
static void advance(struct iovec* iov, int* count, int* first, size_t sent) {
  while (sent > 0 && *first < *count) {
    struct iovec* v = &iov[*first];
    size_t take = sent < v->iov_len ? sent : v->iov_len;
    v->iov_base = (char*)v->iov_base + take;
    v->iov_len -= take;
    sent -= take;
    if (v->iov_len == 0) ++*first;
  }
}

static int send_failed(int error, const winnow_wire_message* m, uint64_t done, winnow_wire_error* err) {
  char what[64];
  describe_outgoing(m, what, sizeof what);
  if (error == EPIPE || error == ECONNRESET)
    return fail(err, WINNOW_ERR_CLOSED, "the peer closed the connection after %" PRIu64 " of %" PRIu64 " bytes of %s",
                done, m->total, what);
  return fail(err, WINNOW_ERR_IO, "sending %s: %s", what, strerror(error));
}

int winnow_send_message(int fd, const winnow_wire_message* m, double timeout_seconds, winnow_wire_error* err) {
  struct iovec iov[WINNOW_WIRE_MAX_SEGMENTS];
  int i, first = 0, count = m->segments;
  uint64_t done = 0;
  for (i = 0; i < count; ++i) {
    iov[i].iov_base = (void*)m->segment[i].data; /* sendmsg only reads it */
    iov[i].iov_len = m->segment[i].size;
  }
  /* Segment 0 is always the message's own prefix (the encoders make it so):
   * taken from m itself, a copied or moved winnow_wire_message still sends
   * its header rather than reading the original's memory. */
  if (count > 0) iov[0].iov_base = (void*)m->prefix;
  while (first < count) {
    struct msghdr msg;
    ssize_t n;
    /* Each wait gets the whole timeout anew: progress restarts the clock. */
    int rc = wait_until(fd, POLLOUT, now_seconds() + timeout_seconds, err);
    if (rc == WINNOW_ERR_TIMEOUT) {
      char what[64];
      describe_outgoing(m, what, sizeof what);
      return fail(err, rc, "sending %s: the peer took no data for %g s (%" PRIu64 " of %" PRIu64 " bytes sent)", what,
                  timeout_seconds, done, m->total);
    }
    if (rc) return rc;
    memset(&msg, 0, sizeof msg);
    msg.msg_iov = iov + first;
    msg.msg_iovlen = (size_t)(count - first);
    n = sendmsg(fd, &msg, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK) continue;
      return send_failed(errno, m, done, err);
    }
    done += (uint64_t)n;
    advance(iov, &count, &first, (size_t)n);
  }
  return ok(err);
}

/* ---- receiving ------------------------------------------------------------- */

/* Reads exactly `size` bytes into buf before `deadline` (one for the whole
 * message: a peer that trickles a byte now and then cannot hold a reader
 * past its timeout). *got counts what arrived (also on failure).
 * WINNOW_OK, _CLOSED (orderly close or reset: no text, the caller words
 * it), _TIMEOUT (no text), _IO. */
static int read_exact(int fd, uint8_t* buf, uint64_t size, double deadline, uint64_t* got, winnow_wire_error* err) {
  *got = 0;
  while (*got < size) {
    uint64_t want = size - *got;
    ssize_t n;
    int rc = wait_until(fd, POLLIN, deadline, err);
    if (rc) return rc;
    n = recv(fd, buf + *got, want > (uint64_t)SSIZE_MAX ? (size_t)SSIZE_MAX : (size_t)want, MSG_DONTWAIT);
    if (n > 0) {
      *got += (uint64_t)n;
    } else if (n == 0 || errno == ECONNRESET) {
      return WINNOW_ERR_CLOSED;
    } else if (errno != EINTR && errno != EAGAIN && errno != EWOULDBLOCK) {
      return fail(err, WINNOW_ERR_IO, "recv: %s", strerror(errno));
    }
  }
  return WINNOW_OK;
}

static int header_failed(int rc, uint64_t got, double timeout_seconds, winnow_wire_error* err) {
  if (rc == WINNOW_ERR_CLOSED && got == 0)
    return fail(err, rc, "the peer closed the connection before a message header");
  if (rc == WINNOW_ERR_CLOSED)
    return fail(err, rc, "the peer closed the connection after %" PRIu64 " of %d header bytes", got,
                WINNOW_WIRE_HEADER_SIZE);
  if (rc == WINNOW_ERR_TIMEOUT && got == 0) return fail(err, rc, "no message within %g s", timeout_seconds);
  if (rc == WINNOW_ERR_TIMEOUT)
    return fail(err, rc, "the message did not arrive within %g s (%" PRIu64 " of %d header bytes had)",
                timeout_seconds, got, WINNOW_WIRE_HEADER_SIZE);
  return rc;
}

static int payload_failed(int rc, const winnow_wire_header* h, uint64_t got, double timeout_seconds,
                          winnow_wire_error* err) {
  uint64_t total = WINNOW_WIRE_HEADER_SIZE + h->length, have = WINNOW_WIRE_HEADER_SIZE + got;
  const char* name = winnow_message_name(h->type);
  if (rc == WINNOW_ERR_CLOSED)
    return fail(err, rc,
                "the peer closed the connection after %" PRIu64 " of %" PRIu64 " bytes of %s (step %" PRId64
                ") had arrived",
                have, total, name, h->step);
  if (rc == WINNOW_ERR_TIMEOUT)
    return fail(err, rc,
                "%s (step %" PRId64 ") did not arrive within %g s: %" PRIu64 " of its %" PRIu64 " bytes had",
                name, h->step, timeout_seconds, have, total);
  return rc;
}

/* Makes *buffer hold at least `size` bytes; the old contents need not
 * survive, so free + malloc (no copy) rather than realloc. */
static int reserve(uint8_t** buffer, size_t* capacity, uint64_t size, const winnow_wire_header* h,
                   winnow_wire_error* err) {
  uint8_t* fresh;
  if (size <= *capacity && *buffer) return WINNOW_OK;
  if (size > SIZE_MAX)
    return fail(err, WINNOW_ERR_MEMORY, "%s payload of %" PRIu64 " bytes does not fit this host's memory",
                winnow_message_name(h->type), size);
  fresh = (uint8_t*)malloc((size_t)size);
  if (!fresh)
    return fail(err, WINNOW_ERR_MEMORY, "out of memory for a %s payload of %" PRIu64 " bytes",
                winnow_message_name(h->type), size);
  free(*buffer);
  *buffer = fresh;
  *capacity = (size_t)size;
  return WINNOW_OK;
}

int winnow_receive_message_into(int fd, uint64_t max_payload, double timeout_seconds, winnow_wire_header* h,
                                uint8_t** buffer, size_t* capacity, winnow_wire_error* err) {
  uint8_t head[WINNOW_WIRE_HEADER_SIZE];
  uint64_t got;
  const double deadline = now_seconds() + timeout_seconds;
  int rc = read_exact(fd, head, sizeof head, deadline, &got, err);
  if (rc) return header_failed(rc, got, timeout_seconds, err);
  /* Checked before anything is allocated (docs/protocol.md, "Framing"). */
  if ((rc = winnow_wire_decode_header(head, max_payload, h, err))) return rc;
  if (h->length == 0) return ok(err);
  if ((rc = reserve(buffer, capacity, h->length, h, err))) return rc;
  rc = read_exact(fd, *buffer, h->length, deadline, &got, err);
  return rc ? payload_failed(rc, h, got, timeout_seconds, err) : ok(err);
}

int winnow_receive_message(int fd, uint64_t max_payload, double timeout_seconds, winnow_wire_header* h,
                           uint8_t** payload, winnow_wire_error* err) {
  size_t capacity = 0;
  int rc;
  *payload = NULL;
  rc = winnow_receive_message_into(fd, max_payload, timeout_seconds, h, payload, &capacity, err);
  if (rc != WINNOW_OK) {
    free(*payload);
    *payload = NULL;
  }
  return rc;
}

void winnow_socket_close(int fd) {
  if (fd >= 0) close(fd);
}
