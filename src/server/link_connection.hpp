#pragma once
// One accepted connection of the DEM server (docs/protocol.md): sends and
// receives whole messages with the configured timeout, and turns every
// failure into a LinkError whose text says which message of which step the
// server was waiting for, from which client.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "link/transport.h"
#include "link/wire.h"

namespace winnow {

// A failure of the link; `code` is a winnow_status (WINNOW_ERR_*).
class LinkError : public std::runtime_error {
 public:
  LinkError(int code, const std::string& what) : std::runtime_error(what), code_(code) {}
  int code() const { return code_; }

 private:
  int code_;
};

struct ReceivedMessage {
  winnow_wire_header header{};
  const std::uint8_t* payload = nullptr;  // valid until the next receive
  double waited = 0.0;  // s until its first byte could be read (the peer at work)
  double read = 0.0;    // s to read it off the socket
};

class LinkConnection {
 public:
  LinkConnection(int fd, double timeout_seconds, std::uint64_t max_payload);
  ~LinkConnection();
  LinkConnection(LinkConnection&& o) noexcept;
  LinkConnection& operator=(LinkConnection&& o) noexcept;
  LinkConnection(const LinkConnection&) = delete;

  // "client 'name' (part p of n)", for messages; set after HELLO.
  void set_peer(const std::string& description) { peer_ = description; }
  const std::string& peer() const { return peer_; }
  // The longest payload receive() accepts (checked before it allocates).
  void set_max_payload(std::uint64_t bytes) { max_payload_ = bytes; }

  // Waits for the next message; `waiting_for` (e.g. "FIELDS of step 12")
  // goes into the error text. An ERROR from the peer becomes a LinkError
  // carrying the peer's code and text.
  ReceivedMessage receive(const std::string& waiting_for);
  void send(const winnow_wire_message& m, const std::string& what);
  // Best effort: tells the peer why the server stops (ignores failures).
  void send_error(int code, const std::string& text) noexcept;

 private:
  int fd_;
  double timeout_;
  std::uint64_t max_payload_;
  std::uint8_t* buffer_ = nullptr;
  std::size_t capacity_ = 0;
  std::string peer_ = "the CFD client";
};

}  // namespace winnow
