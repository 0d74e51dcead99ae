#include "server/link_connection.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cstdlib>
#include <string>
#include <utility>

namespace winnow {

LinkConnection::LinkConnection(int fd, double timeout_seconds, std::uint64_t max_payload)
    : fd_(fd), timeout_(timeout_seconds), max_payload_(max_payload) {}

LinkConnection::~LinkConnection() {
  winnow_socket_close(fd_);
  std::free(buffer_);
}

LinkConnection::LinkConnection(LinkConnection&& o) noexcept
    : fd_(o.fd_), timeout_(o.timeout_), max_payload_(o.max_payload_), buffer_(o.buffer_), capacity_(o.capacity_),
      peer_(std::move(o.peer_)) {
  o.fd_ = -1;
  o.buffer_ = nullptr;
  o.capacity_ = 0;
}

LinkConnection& LinkConnection::operator=(LinkConnection&& o) noexcept {
  std::swap(fd_, o.fd_);
  std::swap(timeout_, o.timeout_);
  std::swap(max_payload_, o.max_payload_);
  std::swap(buffer_, o.buffer_);
  std::swap(capacity_, o.capacity_);
  std::swap(peer_, o.peer_);
  return *this;
}

ReceivedMessage LinkConnection::receive(const std::string& waiting_for) {
  ReceivedMessage m;
  winnow_wire_error err{};
  // Waiting for the first byte is timed apart from reading the message.
  const double t0 = winnow_monotonic_seconds();
  int rc = winnow_wait_readable(fd_, timeout_, &err);
  const double t1 = winnow_monotonic_seconds();
  m.waited = t1 - t0;
  if (rc == WINNOW_ERR_TIMEOUT)
    throw LinkError(rc, fmt::format("waiting for {} from {}: no message within {:g} s", waiting_for, peer_, timeout_));
  if (rc == WINNOW_OK)
    rc = winnow_receive_message_into(fd_, max_payload_, std::max(timeout_ - m.waited, 1e-3), &m.header, &buffer_,
                                     &capacity_, &err);
  m.read = winnow_monotonic_seconds() - t1;
  if (rc != WINNOW_OK)
    throw LinkError(rc, fmt::format("waiting for {} from {}: {}", waiting_for, peer_, err.text));
  m.payload = buffer_;
  if (m.header.type == WINNOW_MSG_ERROR) {
    winnow_msg_error e{};
    if (winnow_wire_decode_error(buffer_, m.header.length, &e, &err) != WINNOW_OK)
      throw LinkError(WINNOW_ERR_PROTOCOL, fmt::format("waiting for {} from {}: a malformed ERROR message: {}",
                                                       waiting_for, peer_, err.text));
    throw LinkError(int(e.code), fmt::format("waiting for {}, {} reported an error ({}): {}", waiting_for, peer_,
                                             winnow_status_name(int(e.code)), std::string(e.text, e.text_length)));
  }
  return m;
}

void LinkConnection::send(const winnow_wire_message& m, const std::string& what) {
  winnow_wire_error err{};
  const int rc = winnow_send_message(fd_, &m, timeout_, &err);
  if (rc != WINNOW_OK) throw LinkError(rc, fmt::format("sending {} to {}: {}", what, peer_, err.text));
}

void LinkConnection::send_error(int code, const std::string& text) noexcept {
  if (fd_ < 0) return;
  winnow_msg_error e{};
  e.code = std::uint32_t(code);
  const std::string t = text.substr(0, WINNOW_WIRE_MAX_TEXT);
  e.text = t.data();
  e.text_length = std::uint32_t(t.size());
  winnow_wire_message m;
  if (winnow_wire_encode_error(&e, &m) != WINNOW_OK) return;
  winnow_wire_error err{};
  winnow_send_message(fd_, &m, timeout_ < 5.0 ? timeout_ : 5.0, &err);
}

}  // namespace winnow
