// Helpers shared by the protocol tests: an outgoing message flattened to
// bytes, and an 8-byte-aligned payload buffer as the decoders expect.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "link/transport.h"
#include "link/wire.h"

namespace winnow_test {

// All segments of a message, concatenated: the bytes that go on the wire.
inline std::vector<uint8_t> flatten(const winnow_wire_message& m) {
  std::vector<uint8_t> out;
  for (int i = 0; i < m.segments; ++i) {
    const auto* p = static_cast<const uint8_t*>(m.segment[i].data);
    out.insert(out.end(), p, p + m.segment[i].size);
  }
  return out;
}

// A payload copied into 8-byte-aligned storage (a vector of uint64_t).
class Payload {
 public:
  Payload() = default;
  Payload(const uint8_t* bytes, size_t size) : size_(size), words_((size + 7) / 8 + 1) {
    if (size) std::memcpy(words_.data(), bytes, size);
  }
  const uint8_t* data() const { return reinterpret_cast<const uint8_t*>(words_.data()); }
  uint8_t* data() { return reinterpret_cast<uint8_t*>(words_.data()); }
  uint64_t size() const { return size_; }

 private:
  uint64_t size_ = 0;
  std::vector<uint64_t> words_;
};

// The payload part of wire bytes (after the 32-byte header).
inline Payload payload_of(const std::vector<uint8_t>& wire) {
  return Payload(wire.data() + WINNOW_WIRE_HEADER_SIZE, wire.size() - WINNOW_WIRE_HEADER_SIZE);
}

inline bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace winnow_test
