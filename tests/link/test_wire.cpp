// The wire format (docs/protocol.md, "Framing" and the payload tables):
// every message type round-trips exactly, the header and a small MESH match
// bytes written by hand from the spec, and every malformed input is refused
// with the right code and words.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "protocol_test_support.hpp"

using winnow_test::contains;
using winnow_test::flatten;
using winnow_test::Payload;
using winnow_test::payload_of;

namespace {

constexpr uint64_t kMaxPayload = 1u << 20;

// Encodes a header with the given fields into 32 bytes.
std::vector<uint8_t> header_bytes(uint16_t type, uint64_t length, int64_t step = 0, uint32_t flags = 0) {
  winnow_wire_header h{WINNOW_PROTOCOL_VERSION, type, flags, length, step};
  std::vector<uint8_t> out(WINNOW_WIRE_HEADER_SIZE);
  winnow_wire_encode_header(&h, out.data());
  return out;
}

// Decodes the header of wire bytes, expecting success and the payload size.
winnow_wire_header decode_ok(const std::vector<uint8_t>& wire) {
  winnow_wire_header h{};
  winnow_wire_error err{};
  EXPECT_EQ(winnow_wire_decode_header(wire.data(), kMaxPayload, &h, &err), WINNOW_OK) << err.text;
  EXPECT_EQ(h.length, wire.size() - WINNOW_WIRE_HEADER_SIZE);
  return h;
}

std::vector<double> ramp(size_t count, double start) {
  std::vector<double> v(count);
  for (size_t i = 0; i < count; ++i) v[i] = start + 0.25 * static_cast<double>(i) - 1e-3 * static_cast<double>(i * i);
  return v;
}

// A view must lie inside the payload, 8-aligned, at the spec's offset.
void expect_view(const double* view, const Payload& p, uint64_t offset) {
  ASSERT_NE(view, nullptr);
  EXPECT_EQ(reinterpret_cast<const uint8_t*>(view), p.data() + offset);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(view) % 8, 0u);
}

void expect_array(const double* got, const std::vector<double>& want) {
  for (size_t i = 0; i < want.size(); ++i) ASSERT_EQ(got[i], want[i]) << "element " << i;
}

// Writes little-endian integers into a byte vector (hand-made bad input).
void put32(std::vector<uint8_t>& b, size_t at, uint32_t v) { std::memcpy(b.data() + at, &v, 4); }
void put64(std::vector<uint8_t>& b, size_t at, uint64_t v) { std::memcpy(b.data() + at, &v, 8); }

}  // namespace

// ---- header ----------------------------------------------------------------

TEST(WireHeader, ByteLayoutMatchesSpec) {
  winnow_wire_header h{1, WINNOW_MSG_RESULTS, WINNOW_RESULTS_FLAG_IMPLICIT_DRAG, 0x0102030405060708ull, -2};
  uint8_t out[WINNOW_WIRE_HEADER_SIZE];
  winnow_wire_encode_header(&h, out);
  const uint8_t want[WINNOW_WIRE_HEADER_SIZE] = {
      0x57, 0x49, 0x4E, 0x57,                          // magic "WINW"
      0x01, 0x00,                                      // version 1
      0x05, 0x00,                                      // type 5 RESULTS
      0x01, 0x00, 0x00, 0x00,                          // flags
      0x00, 0x00, 0x00, 0x00,                          // reserved
      0x08, 0x07, 0x06, 0x05, 0x04, 0x03, 0x02, 0x01,  // length
      0xFE, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}; // step -2
  EXPECT_EQ(std::memcmp(out, want, sizeof want), 0);
}

TEST(WireHeader, RoundTrip) {
  winnow_wire_header h{1, WINNOW_MSG_FIELDS, 0, 1234, 987654321012345ll}, back{};
  uint8_t out[WINNOW_WIRE_HEADER_SIZE];
  winnow_wire_error err{};
  winnow_wire_encode_header(&h, out);
  ASSERT_EQ(winnow_wire_decode_header(out, 1234, &back, &err), WINNOW_OK) << err.text;
  EXPECT_EQ(back.version, 1);
  EXPECT_EQ(back.type, WINNOW_MSG_FIELDS);
  EXPECT_EQ(back.flags, 0u);
  EXPECT_EQ(back.length, 1234u);
  EXPECT_EQ(back.step, 987654321012345ll);
  EXPECT_STREQ(err.text, "");
}

TEST(WireHeader, RefusesBadMagic) {
  auto b = header_bytes(WINNOW_MSG_END, 0);
  b[3] = 'X';
  winnow_wire_header h{};
  winnow_wire_error err{};
  EXPECT_EQ(winnow_wire_decode_header(b.data(), kMaxPayload, &h, &err), WINNOW_ERR_PROTOCOL);
  EXPECT_TRUE(contains(err.text, "magic")) << err.text;
  EXPECT_TRUE(contains(err.text, "0x58")) << err.text;
}

TEST(WireHeader, RefusesVersion2ButFillsHeader) {
  auto b = header_bytes(WINNOW_MSG_HELLO, 40, 0);
  b[4] = 2;
  winnow_wire_header h{};
  winnow_wire_error err{};
  EXPECT_EQ(winnow_wire_decode_header(b.data(), kMaxPayload, &h, &err), WINNOW_ERR_VERSION);
  EXPECT_TRUE(contains(err.text, "version 2")) << err.text;
  EXPECT_EQ(h.version, 2);  // the server answers in words (docs/protocol.md, HELLO)
  EXPECT_EQ(h.type, WINNOW_MSG_HELLO);
  EXPECT_EQ(h.length, 40u);
}

TEST(WireHeader, RefusesUnknownTypes) {
  for (uint16_t type : {uint16_t(0), uint16_t(9), uint16_t(0xFFFF)}) {
    auto b = header_bytes(type, 0);
    winnow_wire_header h{};
    winnow_wire_error err{};
    EXPECT_EQ(winnow_wire_decode_header(b.data(), kMaxPayload, &h, &err), WINNOW_ERR_PROTOCOL) << type;
    EXPECT_TRUE(contains(err.text, "unknown message type " + std::to_string(type))) << err.text;
  }
}

TEST(WireHeader, RefusesNonzeroReserved) {
  auto b = header_bytes(WINNOW_MSG_END, 0);
  put32(b, 12, 0x10);
  winnow_wire_header h{};
  winnow_wire_error err{};
  EXPECT_EQ(winnow_wire_decode_header(b.data(), kMaxPayload, &h, &err), WINNOW_ERR_PROTOCOL);
  EXPECT_TRUE(contains(err.text, "reserved")) << err.text;
  EXPECT_TRUE(contains(err.text, "0x00000010")) << err.text;
}

TEST(WireHeader, RefusesLengthAboveMaximum) {
  auto b = header_bytes(WINNOW_MSG_FIELDS, (1ull << 62), 3);
  winnow_wire_header h{};
  winnow_wire_error err{};
  EXPECT_EQ(winnow_wire_decode_header(b.data(), kMaxPayload, &h, &err), WINNOW_ERR_TOO_LARGE);
  EXPECT_TRUE(contains(err.text, "FIELDS announces a payload of 4611686018427387904 bytes")) << err.text;
  EXPECT_TRUE(contains(err.text, "maximum of 1048576")) << err.text;
  // Exactly the maximum is fine.
  b = header_bytes(WINNOW_MSG_FIELDS, kMaxPayload, 3);
  EXPECT_EQ(winnow_wire_decode_header(b.data(), kMaxPayload, &h, &err), WINNOW_OK);
}

TEST(WireHeader, RefusesUndefinedFlags) {
  auto b = header_bytes(WINNOW_MSG_MESH, 0, 0, 1);  // bit 0 is defined only for RESULTS
  winnow_wire_header h{};
  winnow_wire_error err{};
  EXPECT_EQ(winnow_wire_decode_header(b.data(), kMaxPayload, &h, &err), WINNOW_ERR_PROTOCOL);
  EXPECT_TRUE(contains(err.text, "flags")) << err.text;
  b = header_bytes(WINNOW_MSG_RESULTS, 0, 0, 4);  // RESULTS define bits 0 and 1 only
  EXPECT_EQ(winnow_wire_decode_header(b.data(), kMaxPayload, &h, &err), WINNOW_ERR_PROTOCOL);
  b = header_bytes(WINNOW_MSG_RESULTS, 0, 0, 3);
  EXPECT_EQ(winnow_wire_decode_header(b.data(), kMaxPayload, &h, &err), WINNOW_OK);
}

// OUTPUT and END carry nothing (docs/protocol.md): a length is refused in
// the header, before any payload is read.
TEST(WireHeader, RefusesPayloadOnOutputAndEnd) {
  for (uint16_t type : {uint16_t(WINNOW_MSG_OUTPUT), uint16_t(WINNOW_MSG_END)}) {
    auto b = header_bytes(type, 8, 4);
    winnow_wire_header h{};
    winnow_wire_error err{};
    EXPECT_EQ(winnow_wire_decode_header(b.data(), kMaxPayload, &h, &err), WINNOW_ERR_PROTOCOL) << type;
    EXPECT_TRUE(contains(err.text, "announces a payload of 8 bytes; it carries none")) << err.text;
    b = header_bytes(type, 0, 4);
    EXPECT_EQ(winnow_wire_decode_header(b.data(), kMaxPayload, &h, &err), WINNOW_OK) << err.text;
  }
}

TEST(WireHeader, MessageNames) {
  EXPECT_STREQ(winnow_message_name(WINNOW_MSG_HELLO), "HELLO");
  EXPECT_STREQ(winnow_message_name(WINNOW_MSG_RESULTS), "RESULTS");
  EXPECT_STREQ(winnow_message_name(WINNOW_MSG_ERROR), "ERROR");
  EXPECT_STREQ(winnow_message_name(0), "unknown");
  EXPECT_STREQ(winnow_message_name(9), "unknown");
}

// ---- sizes -----------------------------------------------------------------

TEST(WireSizes, MatchSpecAndSaturateOnOverflow) {
  EXPECT_EQ(winnow_wire_mesh_size(5), 24u + 32u * 5);
  EXPECT_EQ(winnow_wire_fields_size(16777216), 32u + 120ull * 16777216);
  EXPECT_EQ(winnow_wire_results_size(7, 0), 16u + 32u * 7);
  EXPECT_EQ(winnow_wire_results_size(7, 1), 16u + 64u * 7);
  EXPECT_EQ(winnow_wire_mesh_size(UINT64_MAX / 16), UINT64_MAX);
  EXPECT_EQ(winnow_wire_fields_size(UINT64_MAX / 100), UINT64_MAX);
  EXPECT_EQ(winnow_wire_results_size(UINT64_MAX / 40, 1), UINT64_MAX);
  EXPECT_EQ(winnow_wire_results_size(UINT64_MAX, 0), UINT64_MAX);
}

// ---- round trips of every type ----------------------------------------------

TEST(WireRoundTrip, Hello) {
  const std::string token("s3cr\0et", 7), name = "openfoam rank 1";
  winnow_msg_hello in{WINNOW_CAP_IMPLICIT_DRAG | 0x80u, 1, 3, token.data(), 7, name.data(),
                      static_cast<uint32_t>(name.size())};
  winnow_wire_message m;
  ASSERT_EQ(winnow_wire_encode_hello(&in, &m), WINNOW_OK);
  auto wire = flatten(m);
  EXPECT_EQ(m.total, wire.size());
  ASSERT_EQ(wire.size(), 32u + 24 + 7 + name.size());
  auto h = decode_ok(wire);
  EXPECT_EQ(h.type, WINNOW_MSG_HELLO);
  EXPECT_EQ(h.step, 0);
  Payload p = payload_of(wire);
  winnow_msg_hello out{};
  winnow_wire_error err{};
  ASSERT_EQ(winnow_wire_decode_hello(p.data(), p.size(), &out, &err), WINNOW_OK) << err.text;
  EXPECT_EQ(out.capabilities, in.capabilities);
  EXPECT_EQ(out.part, 1u);
  EXPECT_EQ(out.parts, 3u);
  EXPECT_EQ(std::string(out.token, out.token_length), std::string(token.data(), 7));
  EXPECT_EQ(std::string(out.name, out.name_length), name);
}

// Names are UTF-8 (docs/protocol.md): HELLO's and WELCOME's decoders refuse
// a name that is not, naming the byte; well-formed multi-byte names pass.
TEST(WireDecode, NamesMustBeUtf8) {
  const std::string good = "r\xC3\xA9seau \xE6\xB5\x81 \xF0\x9F\x8C\x8A", bad_names[] = {
      "caf\xC3", "\xC0\xAF overlong", "\xED\xA0\x80 surrogate", "\xF4\x90\x80\x80 above U+10FFFF", "x\xFFy"};
  // The decoded name, copied out while its payload lives ("" when refused).
  auto hello_of = [](const std::string& name, std::string& decoded, winnow_wire_error& err) {
    winnow_msg_hello in{0, 0, 1, nullptr, 0, name.data(), static_cast<uint32_t>(name.size())};
    winnow_wire_message m;
    EXPECT_EQ(winnow_wire_encode_hello(&in, &m), WINNOW_OK);
    const Payload p = payload_of(flatten(m));
    winnow_msg_hello out{};
    const int rc = winnow_wire_decode_hello(p.data(), p.size(), &out, &err);
    decoded = rc == WINNOW_OK ? std::string(out.name, out.name_length) : "";
    return rc;
  };
  std::string out;
  winnow_wire_error err{};
  EXPECT_EQ(hello_of(good, out, err), WINNOW_OK) << err.text;
  EXPECT_EQ(out, good);
  for (const std::string& bad : bad_names) {
    EXPECT_EQ(hello_of(bad, out, err), WINNOW_ERR_PROTOCOL) << bad;
    EXPECT_TRUE(contains(err.text, "HELLO name is not UTF-8")) << err.text;
  }
  EXPECT_EQ(hello_of("x\xFFy", out, err), WINNOW_ERR_PROTOCOL);
  EXPECT_TRUE(contains(err.text, "byte 1 of 3")) << err.text;
  winnow_msg_welcome w{0, bad_names[0].data(), static_cast<uint32_t>(bad_names[0].size())};
  winnow_wire_message m;
  ASSERT_EQ(winnow_wire_encode_welcome(&w, &m), WINNOW_OK);
  const Payload p = payload_of(flatten(m));
  winnow_msg_welcome back{};
  EXPECT_EQ(winnow_wire_decode_welcome(p.data(), p.size(), &back, &err), WINNOW_ERR_PROTOCOL);
  EXPECT_TRUE(contains(err.text, "WELCOME name is not UTF-8")) << err.text;
}

TEST(WireRoundTrip, HelloWithoutTokenOrName) {
  winnow_msg_hello in{0, 0, 1, nullptr, 0, nullptr, 0};
  winnow_wire_message m;
  ASSERT_EQ(winnow_wire_encode_hello(&in, &m), WINNOW_OK);
  auto wire = flatten(m);
  ASSERT_EQ(wire.size(), 32u + 24);
  decode_ok(wire);
  Payload p = payload_of(wire);
  winnow_msg_hello out{};
  winnow_wire_error err{};
  ASSERT_EQ(winnow_wire_decode_hello(p.data(), p.size(), &out, &err), WINNOW_OK) << err.text;
  EXPECT_EQ(out.token_length, 0u);
  EXPECT_EQ(out.name_length, 0u);
  EXPECT_EQ(out.parts, 1u);
}

TEST(WireRoundTrip, Welcome) {
  const std::string name = "winnow 0.1.0";
  winnow_msg_welcome in{WINNOW_CAP_IMPLICIT_DRAG, name.data(), static_cast<uint32_t>(name.size())};
  winnow_wire_message m;
  ASSERT_EQ(winnow_wire_encode_welcome(&in, &m), WINNOW_OK);
  auto wire = flatten(m);
  ASSERT_EQ(wire.size(), 32u + 8 + name.size());
  EXPECT_EQ(decode_ok(wire).type, WINNOW_MSG_WELCOME);
  Payload p = payload_of(wire);
  winnow_msg_welcome out{};
  winnow_wire_error err{};
  ASSERT_EQ(winnow_wire_decode_welcome(p.data(), p.size(), &out, &err), WINNOW_OK) << err.text;
  EXPECT_EQ(out.capabilities, WINNOW_CAP_IMPLICIT_DRAG);
  EXPECT_EQ(std::string(out.name, out.name_length), name);
}

TEST(WireRoundTrip, Mesh) {
  const uint64_t n = 5;
  auto centres = ramp(3 * n, -1.0), volumes = ramp(n, 1e-6);
  winnow_msg_mesh in{n, 1e-4, 12.5, centres.data(), volumes.data()};
  winnow_wire_message m;
  ASSERT_EQ(winnow_wire_encode_mesh(42, &in, &m), WINNOW_OK);
  auto wire = flatten(m);
  ASSERT_EQ(wire.size(), 32 + winnow_wire_mesh_size(n));
  auto h = decode_ok(wire);
  EXPECT_EQ(h.type, WINNOW_MSG_MESH);
  EXPECT_EQ(h.step, 42);
  Payload p = payload_of(wire);
  winnow_msg_mesh out{};
  winnow_wire_error err{};
  ASSERT_EQ(winnow_wire_decode_mesh(p.data(), p.size(), n, &out, &err), WINNOW_OK) << err.text;
  EXPECT_EQ(out.cells, n);
  EXPECT_EQ(out.time_step, 1e-4);
  EXPECT_EQ(out.start_time, 12.5);
  expect_view(out.centres, p, 24);
  expect_view(out.volumes, p, 24 + 24 * n);
  expect_array(out.centres, centres);
  expect_array(out.volumes, volumes);
}

TEST(WireRoundTrip, Fields) {
  const uint64_t n = 4;
  auto u = ramp(3 * n, 0.5), grad = ramp(9 * n, -3.0), gp = ramp(3 * n, 100.0);
  winnow_msg_fields in{n, 1.2, 1.8e-5, 2e-4, u.data(), grad.data(), gp.data()};
  winnow_wire_message m;
  ASSERT_EQ(winnow_wire_encode_fields(7, &in, &m), WINNOW_OK);
  auto wire = flatten(m);
  ASSERT_EQ(wire.size(), 32 + winnow_wire_fields_size(n));
  auto h = decode_ok(wire);
  EXPECT_EQ(h.type, WINNOW_MSG_FIELDS);
  EXPECT_EQ(h.step, 7);
  Payload p = payload_of(wire);
  winnow_msg_fields out{};
  winnow_wire_error err{};
  ASSERT_EQ(winnow_wire_decode_fields(p.data(), p.size(), n, &out, &err), WINNOW_OK) << err.text;
  EXPECT_EQ(out.cells, n);
  EXPECT_EQ(out.density, 1.2);
  EXPECT_EQ(out.viscosity, 1.8e-5);
  EXPECT_EQ(out.time_step, 2e-4);
  expect_view(out.velocity, p, 32);
  expect_view(out.velocity_gradient, p, 32 + 24 * n);
  expect_view(out.pressure_gradient, p, 32 + 96 * n);
  expect_array(out.velocity, u);
  expect_array(out.velocity_gradient, grad);
  expect_array(out.pressure_gradient, gp);
}

TEST(WireRoundTrip, ResultsWithoutImplicitDrag) {
  const uint64_t n = 3;
  auto eps = ramp(n, 0.4), src = ramp(3 * n, -50.0);
  winnow_msg_results in{n, 0.75, 0, eps.data(), src.data(), nullptr, nullptr, 0, nullptr};
  winnow_wire_message m;
  ASSERT_EQ(winnow_wire_encode_results(9, &in, &m), WINNOW_OK);
  auto wire = flatten(m);
  ASSERT_EQ(wire.size(), 32 + winnow_wire_results_size(n, 0));
  auto h = decode_ok(wire);
  EXPECT_EQ(h.type, WINNOW_MSG_RESULTS);
  EXPECT_EQ(h.flags, 0u);
  EXPECT_EQ(h.step, 9);
  Payload p = payload_of(wire);
  winnow_msg_results out{};
  winnow_wire_error err{};
  ASSERT_EQ(winnow_wire_decode_results(p.data(), p.size(), h.flags, n, &out, &err), WINNOW_OK) << err.text;
  EXPECT_EQ(out.cells, n);
  EXPECT_EQ(out.time, 0.75);
  EXPECT_EQ(out.implicit_drag, 0);
  expect_view(out.void_fraction, p, 16);
  expect_view(out.source, p, 16 + 8 * n);
  EXPECT_EQ(out.drag_coefficient, nullptr);
  EXPECT_EQ(out.particle_velocity, nullptr);
  expect_array(out.void_fraction, eps);
  expect_array(out.source, src);
}

TEST(WireRoundTrip, ResultsWithImplicitDrag) {
  const uint64_t n = 3;
  auto eps = ramp(n, 0.4), src = ramp(3 * n, -50.0), beta = ramp(n, 1e4), vbar = ramp(3 * n, 0.01);
  winnow_msg_results in{n, 1.5, 1, eps.data(), src.data(), beta.data(), vbar.data(), 0, nullptr};
  winnow_wire_message m;
  ASSERT_EQ(winnow_wire_encode_results(10, &in, &m), WINNOW_OK);
  auto wire = flatten(m);
  ASSERT_EQ(wire.size(), 32 + winnow_wire_results_size(n, 1));
  auto h = decode_ok(wire);
  EXPECT_EQ(h.flags, WINNOW_RESULTS_FLAG_IMPLICIT_DRAG);
  Payload p = payload_of(wire);
  winnow_msg_results out{};
  winnow_wire_error err{};
  ASSERT_EQ(winnow_wire_decode_results(p.data(), p.size(), h.flags, n, &out, &err), WINNOW_OK) << err.text;
  EXPECT_EQ(out.implicit_drag, 1);
  EXPECT_EQ(out.time, 1.5);
  expect_view(out.void_fraction, p, 16);
  expect_view(out.source, p, 16 + 8 * n);
  expect_view(out.drag_coefficient, p, 16 + 32 * n);
  expect_view(out.particle_velocity, p, 16 + 40 * n);
  expect_array(out.void_fraction, eps);
  expect_array(out.source, src);
  expect_array(out.drag_coefficient, beta);
  expect_array(out.particle_velocity, vbar);
}

TEST(WireRoundTrip, OutputAndEnd) {
  for (uint16_t type : {uint16_t(WINNOW_MSG_OUTPUT), uint16_t(WINNOW_MSG_END)}) {
    winnow_wire_message m;
    ASSERT_EQ(winnow_wire_encode_empty(type, 17, &m), WINNOW_OK);
    auto wire = flatten(m);
    ASSERT_EQ(wire.size(), 32u);
    auto h = decode_ok(wire);
    EXPECT_EQ(h.type, type);
    EXPECT_EQ(h.length, 0u);
    EXPECT_EQ(h.step, 17);
  }
}

TEST(WireRoundTrip, Error) {
  const std::string text = "cell 3 has a non-finite velocity; check the CFD solution";
  winnow_msg_error in{WINNOW_ERR_DATA, text.data(), static_cast<uint32_t>(text.size())};
  winnow_wire_message m;
  ASSERT_EQ(winnow_wire_encode_error(&in, &m), WINNOW_OK);
  auto wire = flatten(m);
  ASSERT_EQ(wire.size(), 32u + 8 + text.size());
  EXPECT_EQ(decode_ok(wire).type, WINNOW_MSG_ERROR);
  Payload p = payload_of(wire);
  winnow_msg_error out{};
  winnow_wire_error err{};
  ASSERT_EQ(winnow_wire_decode_error(p.data(), p.size(), &out, &err), WINNOW_OK) << err.text;
  EXPECT_EQ(out.code, static_cast<uint32_t>(WINNOW_ERR_DATA));
  EXPECT_EQ(std::string(out.text, out.text_length), text);
}

// A MESH of one cell against bytes written by hand from the spec's tables.
TEST(WireRoundTrip, SmallMeshByteLayout) {
  const double centre[3] = {1.0, -2.0, 0.25}, volume[1] = {0.125};
  winnow_msg_mesh in{1, 0.5, 2.0, centre, volume};
  winnow_wire_message m;
  ASSERT_EQ(winnow_wire_encode_mesh(3, &in, &m), WINNOW_OK);
  const std::vector<uint8_t> want = {
      'W', 'I', 'N', 'W', 1, 0, 3, 0,                    // magic, version 1, type 3 MESH
      0, 0, 0, 0, 0, 0, 0, 0,                            // flags, reserved
      56, 0, 0, 0, 0, 0, 0, 0,                           // length = 24 + 32 x 1
      3, 0, 0, 0, 0, 0, 0, 0,                            // step 3
      1, 0, 0, 0, 0, 0, 0, 0,                            // n = 1
      0, 0, 0, 0, 0, 0, 0xE0, 0x3F,                      // dt = 0.5
      0, 0, 0, 0, 0, 0, 0x00, 0x40,                      // start time = 2.0
      0, 0, 0, 0, 0, 0, 0xF0, 0x3F,                      // centre x = 1.0
      0, 0, 0, 0, 0, 0, 0x00, 0xC0,                      // centre y = -2.0
      0, 0, 0, 0, 0, 0, 0xD0, 0x3F,                      // centre z = 0.25
      0, 0, 0, 0, 0, 0, 0xC0, 0x3F};                     // volume = 0.125
  EXPECT_EQ(flatten(m), want);
}

// ---- encoders refuse what the protocol cannot carry -------------------------

TEST(WireEncode, RefusesOverlongStringsAndNullData) {
  std::string big(WINNOW_WIRE_MAX_TOKEN + 1, 'x');
  winnow_wire_message m;
  winnow_msg_hello hello{0, 0, 1, big.data(), WINNOW_WIRE_MAX_TOKEN + 1, nullptr, 0};
  EXPECT_EQ(winnow_wire_encode_hello(&hello, &m), WINNOW_ERR_ARGUMENT);
  hello = {0, 0, 1, big.data(), WINNOW_WIRE_MAX_TOKEN, big.data(), WINNOW_WIRE_MAX_NAME + 1};
  EXPECT_EQ(winnow_wire_encode_hello(&hello, &m), WINNOW_ERR_ARGUMENT);
  hello = {0, 0, 1, nullptr, 3, nullptr, 0};
  EXPECT_EQ(winnow_wire_encode_hello(&hello, &m), WINNOW_ERR_ARGUMENT);
  hello = {0, 0, 1, big.data(), WINNOW_WIRE_MAX_TOKEN, big.data(), WINNOW_WIRE_MAX_NAME};
  EXPECT_EQ(winnow_wire_encode_hello(&hello, &m), WINNOW_OK);
  winnow_msg_welcome welcome{0, big.data(), WINNOW_WIRE_MAX_NAME + 1};
  EXPECT_EQ(winnow_wire_encode_welcome(&welcome, &m), WINNOW_ERR_ARGUMENT);
  std::string text(WINNOW_WIRE_MAX_TEXT + 1, 'e');
  winnow_msg_error error{1, text.data(), WINNOW_WIRE_MAX_TEXT + 1};
  EXPECT_EQ(winnow_wire_encode_error(&error, &m), WINNOW_ERR_ARGUMENT);
  error.text_length = WINNOW_WIRE_MAX_TEXT;
  EXPECT_EQ(winnow_wire_encode_error(&error, &m), WINNOW_OK);
}

TEST(WireEncode, RefusesNullArraysAndOverflow) {
  double a[9] = {0};
  winnow_wire_message m;
  winnow_msg_mesh mesh{1, 1.0, 0.0, nullptr, a};
  EXPECT_EQ(winnow_wire_encode_mesh(0, &mesh, &m), WINNOW_ERR_ARGUMENT);
  mesh = {UINT64_MAX / 8, 1.0, 0.0, a, a};
  EXPECT_EQ(winnow_wire_encode_mesh(0, &mesh, &m), WINNOW_ERR_ARGUMENT);
  winnow_msg_fields fields{1, 1.0, 1.0, 1.0, a, nullptr, a};
  EXPECT_EQ(winnow_wire_encode_fields(1, &fields, &m), WINNOW_ERR_ARGUMENT);
  winnow_msg_results results{1, 0.0, 1, a, a, nullptr, a, 0, nullptr};
  EXPECT_EQ(winnow_wire_encode_results(1, &results, &m), WINNOW_ERR_ARGUMENT);
  results.implicit_drag = 0;  // the drag arrays are not needed then
  EXPECT_EQ(winnow_wire_encode_results(1, &results, &m), WINNOW_OK);
  EXPECT_EQ(winnow_wire_encode_empty(WINNOW_MSG_MESH, 0, &m), WINNOW_ERR_ARGUMENT);
}

// ---- malformed payloads ---------------------------------------------------------

namespace {

// Runs a decoder over hand-made bytes and checks the code and the words.
template <class Decode>
void expect_refused(Decode decode, std::vector<uint8_t> bytes, int code, const std::string& words) {
  Payload p(bytes.data(), bytes.size());
  winnow_wire_error err{};
  EXPECT_EQ(decode(p.data(), p.size(), &err), code) << err.text;
  EXPECT_TRUE(contains(err.text, words)) << "got: " << err.text << "\nwanted: " << words;
}

std::vector<uint8_t> hello_payload(uint32_t t, uint32_t m, size_t extra_bytes) {
  std::vector<uint8_t> b(24 + extra_bytes, 'a');
  put32(b, 0, 0);
  put32(b, 4, 0);
  put32(b, 8, 1);
  put32(b, 12, t);
  put32(b, 16, m);
  put32(b, 20, 0);
  return b;
}

std::vector<uint8_t> counted_payload(uint64_t n, size_t size) {
  std::vector<uint8_t> b(size, 0);
  if (size >= 8) put64(b, 0, n);
  return b;
}

}  // namespace

TEST(WireMalformed, Hello) {
  auto decode = [](const uint8_t* p, uint64_t len, winnow_wire_error* err) {
    winnow_msg_hello out;
    return winnow_wire_decode_hello(p, len, &out, err);
  };
  expect_refused(decode, std::vector<uint8_t>(20, 0), WINNOW_ERR_PROTOCOL,
                 "HELLO payload is 20 bytes, shorter than its 24-byte fixed part");
  expect_refused(decode, hello_payload(10, 4, 9), WINNOW_ERR_PROTOCOL,
                 "HELLO payload is 33 bytes but 24 + 10 (token) + 4 (name) = 38");  // truncated strings
  expect_refused(decode, hello_payload(2, 2, 5), WINNOW_ERR_PROTOCOL, "HELLO payload is 29 bytes but 24 + 2 (token) + 2 (name) = 28");
  expect_refused(decode, hello_payload(1025, 0, 1025), WINNOW_ERR_PROTOCOL, "HELLO token length is 1025 bytes, above the maximum of 1024");
  expect_refused(decode, hello_payload(0, 257, 257), WINNOW_ERR_PROTOCOL, "HELLO name length is 257 bytes, above the maximum of 256");
  expect_refused(decode, hello_payload(0xFFFFFFFFu, 0xFFFFFFFFu, 0), WINNOW_ERR_PROTOCOL, "above the maximum");
  auto b = hello_payload(0, 0, 0);
  put32(b, 20, 7);
  expect_refused(decode, b, WINNOW_ERR_PROTOCOL, "HELLO reserved field is 0x00000007, must be 0");
}

TEST(WireMalformed, Welcome) {
  auto decode = [](const uint8_t* p, uint64_t len, winnow_wire_error* err) {
    winnow_msg_welcome out;
    return winnow_wire_decode_welcome(p, len, &out, err);
  };
  std::vector<uint8_t> b(8 + 3, 'n');
  put32(b, 0, 1);
  put32(b, 4, 5);  // name of 5 bytes, 3 present
  expect_refused(decode, b, WINNOW_ERR_PROTOCOL, "WELCOME payload is 11 bytes but 8 + 5 (name) = 13");
  put32(b, 4, 2);
  expect_refused(decode, b, WINNOW_ERR_PROTOCOL, "WELCOME payload is 11 bytes but 8 + 2 (name) = 10");
  put32(b, 4, 300);
  expect_refused(decode, b, WINNOW_ERR_PROTOCOL, "WELCOME name length is 300 bytes, above the maximum of 256");
  expect_refused(decode, std::vector<uint8_t>(4, 0), WINNOW_ERR_PROTOCOL, "WELCOME payload is 4 bytes, shorter than its 8-byte fixed part");
}

TEST(WireMalformed, Mesh) {
  auto decode = [](const uint8_t* p, uint64_t len, winnow_wire_error* err) {
    winnow_msg_mesh out;
    return winnow_wire_decode_mesh(p, len, 100, &out, err);
  };
  expect_refused(decode, counted_payload(5, 1000), WINNOW_ERR_PROTOCOL,
                 "MESH payload is 1000 bytes but 24 + 32 x 5 = 184 for 5 cells");
  expect_refused(decode, counted_payload(5, 183), WINNOW_ERR_PROTOCOL, "MESH payload is 183 bytes but 24 + 32 x 5 = 184");
  expect_refused(decode, counted_payload(101, winnow_wire_mesh_size(101)), WINNOW_ERR_TOO_LARGE,
                 "MESH announces 101 cells, above the maximum of 100");
  expect_refused(decode, counted_payload(1, 16), WINNOW_ERR_PROTOCOL, "MESH payload is 16 bytes, shorter than its 24-byte fixed part");
  // A count whose size overflows 64 bits, with no cell limit to stop it first.
  auto unlimited = [](const uint8_t* p, uint64_t len, winnow_wire_error* err) {
    winnow_msg_mesh out;
    return winnow_wire_decode_mesh(p, len, UINT64_MAX, &out, err);
  };
  expect_refused(unlimited, counted_payload(UINT64_MAX / 16, 24), WINNOW_ERR_PROTOCOL, "overflows 64 bits");
}

TEST(WireMalformed, Fields) {
  auto decode = [](const uint8_t* p, uint64_t len, winnow_wire_error* err) {
    winnow_msg_fields out;
    return winnow_wire_decode_fields(p, len, 10, &out, err);
  };
  expect_refused(decode, counted_payload(2, 32 + 120 * 2 - 8), WINNOW_ERR_PROTOCOL,
                 "FIELDS payload is 264 bytes but 32 + 120 x 2 = 272 for 2 cells");
  expect_refused(decode, counted_payload(11, winnow_wire_fields_size(11)), WINNOW_ERR_TOO_LARGE,
                 "FIELDS announces 11 cells, above the maximum of 10");
  expect_refused(decode, counted_payload(0, 24), WINNOW_ERR_PROTOCOL, "shorter than its 32-byte fixed part");
}

TEST(WireMalformed, ResultsWithAndWithoutFlag) {
  auto plain = [](const uint8_t* p, uint64_t len, winnow_wire_error* err) {
    winnow_msg_results out;
    return winnow_wire_decode_results(p, len, 0, 10, &out, err);
  };
  auto drag = [](const uint8_t* p, uint64_t len, winnow_wire_error* err) {
    winnow_msg_results out;
    return winnow_wire_decode_results(p, len, WINNOW_RESULTS_FLAG_IMPLICIT_DRAG, 10, &out, err);
  };
  // A RESULTS with drag arrays but without the flag, and the other way round.
  expect_refused(plain, counted_payload(3, 16 + 64 * 3), WINNOW_ERR_PROTOCOL,
                 "RESULTS payload is 208 bytes but 16 + 32 x 3 = 112 for 3 cells");
  expect_refused(drag, counted_payload(3, 16 + 32 * 3), WINNOW_ERR_PROTOCOL,
                 "RESULTS (with implicit drag) payload is 112 bytes but 16 + 64 x 3 = 208 for 3 cells");
  expect_refused(plain, counted_payload(11, winnow_wire_results_size(11, 0)), WINNOW_ERR_TOO_LARGE,
                 "RESULTS announces 11 cells, above the maximum of 10");
  expect_refused(drag, counted_payload(11, winnow_wire_results_size(11, 1)), WINNOW_ERR_TOO_LARGE, "11 cells");
  expect_refused(plain, counted_payload(0, 8), WINNOW_ERR_PROTOCOL, "shorter than its 16-byte fixed part");
  auto bad_flags = [](const uint8_t* p, uint64_t len, winnow_wire_error* err) {
    winnow_msg_results out;
    return winnow_wire_decode_results(p, len, 4, 10, &out, err);
  };
  expect_refused(bad_flags, counted_payload(1, 48), WINNOW_ERR_PROTOCOL, "bits other than IMPLICIT_DRAG");
}

TEST(WireMalformed, Error) {
  auto decode = [](const uint8_t* p, uint64_t len, winnow_wire_error* err) {
    winnow_msg_error out;
    return winnow_wire_decode_error(p, len, &out, err);
  };
  std::vector<uint8_t> b(8 + 10, 't');
  put32(b, 0, 6);
  put32(b, 4, 20);  // truncated text
  expect_refused(decode, b, WINNOW_ERR_PROTOCOL, "ERROR payload is 18 bytes but 8 + 20 (text) = 28");
  put32(b, 4, 4097);
  expect_refused(decode, b, WINNOW_ERR_PROTOCOL, "ERROR text length is 4097 bytes, above the maximum of 4096");
  expect_refused(decode, std::vector<uint8_t>(7, 0), WINNOW_ERR_PROTOCOL, "ERROR payload is 7 bytes, shorter than its 8-byte fixed part");
}

TEST(WireMalformed, EmptyAndMisalignedBuffers) {
  winnow_msg_mesh mesh;
  winnow_wire_error err{};
  EXPECT_EQ(winnow_wire_decode_mesh(nullptr, 0, 10, &mesh, &err), WINNOW_ERR_PROTOCOL);
  EXPECT_TRUE(contains(err.text, "MESH payload is 0 bytes")) << err.text;
  Payload p = payload_of(std::vector<uint8_t>(32 + 64, 0));
  EXPECT_EQ(winnow_wire_decode_mesh(p.data() + 1, 56, 10, &mesh, &err), WINNOW_ERR_ARGUMENT);
  EXPECT_TRUE(contains(err.text, "not 8-byte aligned")) << err.text;
  // Decoders also work without an error buffer.
  EXPECT_EQ(winnow_wire_decode_mesh(nullptr, 0, 10, &mesh, nullptr), WINNOW_ERR_PROTOCOL);
}

// RESULTS with the DEM summary (flag bit 1): eight doubles after the arrays,
// with and without the implicit-drag arrays; a length that leaves out the
// summary is refused.
TEST(WireRoundTrip, ResultsWithDemSummary) {
  const uint64_t n = 3;
  auto eps = ramp(n, 0.4), src = ramp(3 * n, -50.0), beta = ramp(n, 1e4), vbar = ramp(3 * n, 0.01);
  auto summary = ramp(WINNOW_DEM_SUMMARY_VALUES, 7.0);
  for (int drag = 0; drag < 2; ++drag) {
    winnow_msg_results in{n, 2.5, drag, eps.data(), src.data(), drag ? beta.data() : nullptr,
                          drag ? vbar.data() : nullptr, 1, summary.data()};
    winnow_wire_message m;
    ASSERT_EQ(winnow_wire_encode_results(11, &in, &m), WINNOW_OK);
    auto wire = flatten(m);
    ASSERT_EQ(wire.size(), 32 + winnow_wire_results_size(n, drag) + 8 * WINNOW_DEM_SUMMARY_VALUES);
    auto h = decode_ok(wire);
    EXPECT_EQ(h.flags, WINNOW_RESULTS_FLAG_DEM_SUMMARY | (drag ? WINNOW_RESULTS_FLAG_IMPLICIT_DRAG : 0u));
    Payload p = payload_of(wire);
    winnow_msg_results out{};
    winnow_wire_error err{};
    ASSERT_EQ(winnow_wire_decode_results(p.data(), p.size(), h.flags, n, &out, &err), WINNOW_OK) << err.text;
    EXPECT_EQ(out.dem_summary, 1);
    expect_view(out.summary, p, 16 + (drag ? 64 : 32) * n);
    expect_array(out.summary, summary);
    expect_array(out.void_fraction, eps);
    EXPECT_EQ(winnow_wire_decode_results(p.data(), p.size() - 64, h.flags, n, &out, &err), WINNOW_ERR_PROTOCOL);
    EXPECT_NE(std::string(err.text).find("DEM summary"), std::string::npos) << err.text;
  }
}
