// Socket transports (docs/protocol.md, "Transport"): address parsing, TCP
// over IPv4 and IPv6 loopback, Unix sockets, timeouts, and a peer that goes
// away mid-message. Every server here binds to loopback only and every wait
// has a timeout.
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "protocol_test_support.hpp"

using winnow_test::contains;
using winnow_test::flatten;

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// A fresh directory for Unix sockets, removed (with what is left in it) at
// the end.
class TempDir {
 public:
  TempDir() {
    char name[] = "/tmp/winnow-proto-XXXXXX";
    const char* made = mkdtemp(name);
    path_ = made ? made : "";
  }
  ~TempDir() {
    if (!path_.empty()) std::system(("rm -rf '" + path_ + "'").c_str());
  }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// A listener with a connected pair of sockets on it.
struct Pair {
  winnow_listener listener{};
  int client = -1, server = -1;
  ~Pair() {
    winnow_socket_close(client);
    winnow_socket_close(server);
    winnow_listener_close(&listener);
  }
};

// Listens on `address`, dials the bound address, accepts.
void connect_pair(const std::string& address, Pair& p) {
  winnow_wire_error err{};
  ASSERT_EQ(winnow_listen(address.c_str(), &p.listener, &err), WINNOW_OK) << err.text;
  ASSERT_EQ(winnow_dial(p.listener.text, 5.0, &p.client, &err), WINNOW_OK) << err.text;
  ASSERT_EQ(winnow_accept(&p.listener, 5.0, &p.server, &err), WINNOW_OK) << err.text;
}

// One MESH from one end to the other, compared byte for byte.
void exchange_mesh(const Pair& p, uint64_t cells) {
  std::vector<double> centres(3 * cells), volumes(cells);
  for (uint64_t i = 0; i < cells; ++i) {
    volumes[i] = 1.0 + double(i);
    for (int k = 0; k < 3; ++k) centres[3 * i + k] = double(i) * 0.1 + k;
  }
  winnow_msg_mesh mesh{cells, 1e-3, 0.0, centres.data(), volumes.data()};
  winnow_wire_message m;
  ASSERT_EQ(winnow_wire_encode_mesh(4, &mesh, &m), WINNOW_OK);
  winnow_wire_error send_err{}, err{};
  int sent = -1;
  // The sender runs beside the receiver so that a message larger than the
  // socket buffers exercises partial writes.
  std::thread sender([&] { sent = winnow_send_message(p.client, &m, 5.0, &send_err); });
  winnow_wire_header h{};
  uint8_t* payload = nullptr;
  int rc = winnow_receive_message(p.server, winnow_wire_mesh_size(cells), 5.0, &h, &payload, &err);
  sender.join();
  ASSERT_EQ(sent, WINNOW_OK) << send_err.text;
  ASSERT_EQ(rc, WINNOW_OK) << err.text;
  EXPECT_EQ(h.type, WINNOW_MSG_MESH);
  EXPECT_EQ(h.step, 4);
  auto wire = flatten(m);
  ASSERT_EQ(h.length + WINNOW_WIRE_HEADER_SIZE, wire.size());
  EXPECT_EQ(std::memcmp(payload, wire.data() + WINNOW_WIRE_HEADER_SIZE, h.length), 0);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(payload) % 8, 0u);
  std::free(payload);
}

void write_raw(int fd, const void* data, size_t size) {
  ASSERT_EQ(send(fd, data, size, MSG_NOSIGNAL), static_cast<ssize_t>(size));
}

}  // namespace

// ---- addresses -------------------------------------------------------------

TEST(TransportAddress, ParsesEveryForm) {
  winnow_address a;
  winnow_wire_error err{};
  ASSERT_EQ(winnow_parse_address("tcp://127.0.0.1:5000", &a, &err), WINNOW_OK) << err.text;
  EXPECT_FALSE(a.is_unix);
  EXPECT_STREQ(a.host, "127.0.0.1");
  EXPECT_EQ(a.port, 5000);
  ASSERT_EQ(winnow_parse_address("localhost:0", &a, &err), WINNOW_OK) << err.text;
  EXPECT_STREQ(a.host, "localhost");
  EXPECT_EQ(a.port, 0);
  ASSERT_EQ(winnow_parse_address("tcp://[::1]:65535", &a, &err), WINNOW_OK) << err.text;
  EXPECT_STREQ(a.host, "::1");
  EXPECT_EQ(a.port, 65535);
  ASSERT_EQ(winnow_parse_address("[fe80::1%lo]:7", &a, &err), WINNOW_OK) << err.text;
  EXPECT_STREQ(a.host, "fe80::1%lo");
  ASSERT_EQ(winnow_parse_address("unix:/tmp/winnow.sock", &a, &err), WINNOW_OK) << err.text;
  EXPECT_TRUE(a.is_unix);
  EXPECT_STREQ(a.host, "/tmp/winnow.sock");
  ASSERT_EQ(winnow_parse_address("unix:relative/x:1", &a, &err), WINNOW_OK) << err.text;
  EXPECT_STREQ(a.host, "relative/x:1");
}

TEST(TransportAddress, RefusesBadOnesInWords) {
  struct Case {
    const char* text;
    const char* words;
  } cases[] = {
      {"", "empty address"},
      {"tcp://127.0.0.1", "no ':PORT'"},
      {"127.0.0.1:", "no port"},
      {"127.0.0.1:65536", "above 65535"},
      {"127.0.0.1:12a", "not a number"},
      {"127.0.0.1:123456", "not a number"},
      {"127.0.0.1:-1", "not a number"},
      {"::1:5000", "in brackets"},
      {"[::1]5000", "expected ':PORT'"},
      {"[::1:5000", "without a closing ']'"},
      {":5000", "no host"},
      {"[]:5000", "no host"},
      {"http://example.org:80", "unknown scheme \"http\""},
      {"unix:", "no socket path"},
  };
  for (const auto& c : cases) {
    winnow_address a;
    winnow_wire_error err{};
    EXPECT_EQ(winnow_parse_address(c.text, &a, &err), WINNOW_ERR_ARGUMENT) << c.text;
    EXPECT_TRUE(contains(err.text, c.words)) << c.text << ": " << err.text;
  }
  winnow_address a;
  winnow_wire_error err{};
  EXPECT_EQ(winnow_parse_address(nullptr, &a, &err), WINNOW_ERR_ARGUMENT);
  std::string long_path = "unix:/" + std::string(200, 'p');
  EXPECT_EQ(winnow_parse_address(long_path.c_str(), &a, &err), WINNOW_ERR_ARGUMENT);
  EXPECT_TRUE(contains(err.text, "at most 107 bytes")) << err.text;
  std::string long_host = std::string(300, 'h') + ":1";
  EXPECT_EQ(winnow_parse_address(long_host.c_str(), &a, &err), WINNOW_ERR_ARGUMENT);
  EXPECT_TRUE(contains(err.text, "host is 300 bytes")) << err.text;
}

TEST(TransportAddress, LoopbackDetection) {
  for (const char* yes : {"127.0.0.1:1", "127.1.2.3:1", "localhost:1", "LocalHost:1", "[::1]:1",
                          "[::ffff:127.0.0.1]:1", "unix:/tmp/x"}) {
    winnow_address a;
    ASSERT_EQ(winnow_parse_address(yes, &a, nullptr), WINNOW_OK) << yes;
    EXPECT_TRUE(winnow_address_is_loopback(&a)) << yes;
  }
  for (const char* no : {"0.0.0.0:1", "10.0.0.1:1", "128.0.0.1:1", "[::]:1", "[fe80::1]:1", "example.org:1",
                         "localhost.example.org:1"}) {
    winnow_address a;
    ASSERT_EQ(winnow_parse_address(no, &a, nullptr), WINNOW_OK) << no;
    EXPECT_FALSE(winnow_address_is_loopback(&a)) << no;
  }
}

// ---- connections -----------------------------------------------------------

TEST(TransportTcp, Ipv4PortZeroReportsTheRealPort) {
  Pair p;
  connect_pair("tcp://127.0.0.1:0", p);
  EXPECT_GT(p.listener.address.port, 0);
  EXPECT_STREQ(p.listener.address.host, "127.0.0.1");
  EXPECT_EQ(std::string(p.listener.text), "tcp://127.0.0.1:" + std::to_string(p.listener.address.port));
  exchange_mesh(p, 3);
}

TEST(TransportTcp, Ipv6Loopback) {
  winnow_listener l{};
  winnow_wire_error err{};
  if (winnow_listen("tcp://[::1]:0", &l, &err) != WINNOW_OK) GTEST_SKIP() << "no IPv6 loopback here: " << err.text;
  winnow_listener_close(&l);
  Pair p;
  connect_pair("tcp://[::1]:0", p);
  EXPECT_GT(p.listener.address.port, 0);
  EXPECT_EQ(std::string(p.listener.text), "tcp://[::1]:" + std::to_string(p.listener.address.port));
  exchange_mesh(p, 2);
}

TEST(TransportTcp, LargeMessageSurvivesPartialWrites) {
  Pair p;
  connect_pair("tcp://127.0.0.1:0", p);
  exchange_mesh(p, 300000);  // 9.6 MB, far above the socket buffers
}

TEST(TransportTcp, DialRefusedAndUnresolvable) {
  // A port that was just free: listen on port 0, close, dial it.
  winnow_listener l{};
  winnow_wire_error err{};
  ASSERT_EQ(winnow_listen("tcp://127.0.0.1:0", &l, &err), WINNOW_OK) << err.text;
  std::string address = l.text;
  winnow_listener_close(&l);
  int fd = -1;
  EXPECT_EQ(winnow_dial(address.c_str(), 2.0, &fd, &err), WINNOW_ERR_CONNECT);
  EXPECT_EQ(fd, -1);
  EXPECT_TRUE(contains(err.text, "cannot connect to " + address)) << err.text;
  EXPECT_TRUE(contains(err.text, "refused")) << err.text;
  EXPECT_EQ(winnow_dial("no-such-host.invalid:5000", 2.0, &fd, &err), WINNOW_ERR_CONNECT);
  EXPECT_TRUE(contains(err.text, "cannot resolve")) << err.text;
  EXPECT_EQ(winnow_dial("127.0.0.1:0", 2.0, &fd, &err), WINNOW_ERR_CONNECT);
  EXPECT_TRUE(contains(err.text, "port 0")) << err.text;
  EXPECT_EQ(winnow_dial("nonsense", 2.0, &fd, &err), WINNOW_ERR_CONNECT);
}

TEST(TransportTcp, ListenRefusesABusyPort) {
  winnow_listener a{}, b{};
  winnow_wire_error err{};
  ASSERT_EQ(winnow_listen("tcp://127.0.0.1:0", &a, &err), WINNOW_OK) << err.text;
  EXPECT_EQ(winnow_listen(a.text, &b, &err), WINNOW_ERR_CONNECT);
  EXPECT_TRUE(contains(err.text, "cannot listen on")) << err.text;
  EXPECT_EQ(b.fd, -1);
  winnow_listener_close(&a);
  winnow_listener_close(&a);  // twice is harmless
}

TEST(TransportUnix, ConnectsAndRemovesItsSocket) {
  TempDir dir;
  std::string path = dir.file("s.sock");
  {
    Pair p;
    connect_pair("unix:" + path, p);
    EXPECT_EQ(std::string(p.listener.text), "unix:" + path);
    EXPECT_TRUE(p.listener.address.is_unix);
    exchange_mesh(p, 1000);
  }
  struct stat st;
  EXPECT_NE(lstat(path.c_str(), &st), 0) << "the socket file is left behind";
}

TEST(TransportUnix, RemovesAStaleSocketButNotALiveOne) {
  TempDir dir;
  std::string path = dir.file("stale.sock");
  // A dead server's socket: bound, then closed without unlinking.
  int fd = socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un sa{};
  sa.sun_family = AF_UNIX;
  std::snprintf(sa.sun_path, sizeof sa.sun_path, "%s", path.c_str());
  ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa), 0);
  close(fd);
  winnow_listener live{}, second{};
  winnow_wire_error err{};
  ASSERT_EQ(winnow_listen(("unix:" + path).c_str(), &live, &err), WINNOW_OK) << err.text;
  EXPECT_EQ(winnow_listen(("unix:" + path).c_str(), &second, &err), WINNOW_ERR_CONNECT);
  EXPECT_TRUE(contains(err.text, "another server is listening")) << err.text;
  // The live server's socket is still there and still answers.
  int c = -1;
  EXPECT_EQ(winnow_dial(live.text, 2.0, &c, &err), WINNOW_OK) << err.text;
  winnow_socket_close(c);
  winnow_listener_close(&live);
}

TEST(TransportUnix, NeverRemovesARegularFile) {
  TempDir dir;
  std::string path = dir.file("not-a-socket");
  std::FILE* f = std::fopen(path.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fputs("data", f);
  std::fclose(f);
  winnow_listener l{};
  winnow_wire_error err{};
  EXPECT_EQ(winnow_listen(("unix:" + path).c_str(), &l, &err), WINNOW_ERR_CONNECT);
  EXPECT_TRUE(contains(err.text, "not a socket")) << err.text;
  struct stat st;
  EXPECT_EQ(lstat(path.c_str(), &st), 0);
  int fd = -1;
  EXPECT_EQ(winnow_dial(("unix:" + dir.file("absent.sock")).c_str(), 1.0, &fd, &err), WINNOW_ERR_CONNECT);
  EXPECT_TRUE(contains(err.text, "No such file")) << err.text;
}

// A Unix listener whose backlog is full: connect cannot complete, and the
// dial gives up at its timeout.
TEST(TransportUnix, DialTimesOutOnAFullBacklog) {
  TempDir dir;
  winnow_listener l{};
  winnow_wire_error err{};
  ASSERT_EQ(winnow_listen(("unix:" + dir.file("full.sock")).c_str(), &l, &err), WINNOW_OK) << err.text;
  std::vector<int> fds;
  int rc = WINNOW_OK;
  double took = 0;
  for (int i = 0; i < 200 && rc == WINNOW_OK; ++i) {
    int fd = -1;
    auto start = std::chrono::steady_clock::now();
    rc = winnow_dial(l.text, 0.3, &fd, &err);
    took = seconds_since(start);
    if (fd >= 0) fds.push_back(fd);
  }
  EXPECT_EQ(rc, WINNOW_ERR_TIMEOUT) << err.text;
  EXPECT_TRUE(contains(err.text, "no answer within 0.3 s")) << err.text;
  EXPECT_GE(took, 0.25);
  EXPECT_LT(took, 2.0);
  for (int fd : fds) winnow_socket_close(fd);
  winnow_listener_close(&l);
}

// ---- timeouts and a vanishing peer -----------------------------------------

TEST(TransportTimeout, AcceptGivesUpInTime) {
  winnow_listener l{};
  winnow_wire_error err{};
  ASSERT_EQ(winnow_listen("tcp://127.0.0.1:0", &l, &err), WINNOW_OK) << err.text;
  int fd = 0;
  auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(winnow_accept(&l, 0.3, &fd, &err), WINNOW_ERR_TIMEOUT);
  double took = seconds_since(start);
  EXPECT_GE(took, 0.29);
  EXPECT_LT(took, 1.5);
  EXPECT_EQ(fd, -1);
  EXPECT_TRUE(contains(err.text, "no connection on tcp://127.0.0.1:")) << err.text;
  winnow_listener_close(&l);
  EXPECT_EQ(winnow_accept(&l, 0.1, &fd, &err), WINNOW_ERR_IO);  // closed listener
}

TEST(TransportTimeout, ReceiveGivesUpInTime) {
  Pair p;
  connect_pair("tcp://127.0.0.1:0", p);
  winnow_wire_header h{};
  uint8_t* payload = reinterpret_cast<uint8_t*>(&h);
  winnow_wire_error err{};
  auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(winnow_receive_message(p.server, 1024, 0.3, &h, &payload, &err), WINNOW_ERR_TIMEOUT);
  double took = seconds_since(start);
  EXPECT_GE(took, 0.29);
  EXPECT_LT(took, 1.5);
  EXPECT_EQ(payload, nullptr);
  EXPECT_TRUE(contains(err.text, "no message within 0.3 s")) << err.text;
  // Mid-message: a header announcing 64 bytes, then 8 of them, then silence.
  winnow_wire_header out{1, WINNOW_MSG_FIELDS, 0, 64, 5};
  uint8_t head[WINNOW_WIRE_HEADER_SIZE + 8] = {0};
  winnow_wire_encode_header(&out, head);
  write_raw(p.client, head, sizeof head);
  EXPECT_EQ(winnow_receive_message(p.server, 1024, 0.3, &h, &payload, &err), WINNOW_ERR_TIMEOUT);
  EXPECT_TRUE(contains(err.text, "FIELDS (step 5) did not arrive within 0.3 s: 40 of its 96 bytes had")) << err.text;
}

// The timeout bounds the whole message: a peer that sends a byte every
// 0.1 s (each wait alone far shorter than the 0.5 s timeout) is cut off
// 0.5 s after the message began, not kept alive byte by byte.
TEST(TransportTimeout, TrickledMessageIsBoundedAsAWhole) {
  Pair p;
  connect_pair("tcp://127.0.0.1:0", p);
  winnow_wire_header out{1, WINNOW_MSG_FIELDS, 0, 64, 5};
  uint8_t head[WINNOW_WIRE_HEADER_SIZE + 64] = {0};
  winnow_wire_encode_header(&out, head);
  std::thread trickle([&] {
    for (std::size_t i = 0; i < sizeof head; ++i) {
      if (send(p.client, head + i, 1, MSG_NOSIGNAL) != 1) return;  // the reader gave up and closed
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });
  winnow_wire_header h{};
  uint8_t* payload = nullptr;
  winnow_wire_error err{};
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(winnow_receive_message(p.server, 1024, 0.5, &h, &payload, &err), WINNOW_ERR_TIMEOUT);
  const double took = seconds_since(start);
  EXPECT_GE(took, 0.49);
  EXPECT_LT(took, 1.5);  // the 96 bytes would take 9.6 s
  EXPECT_TRUE(contains(err.text, "did not arrive within 0.5 s")) << err.text;
  winnow_socket_close(p.server);
  p.server = -1;
  trickle.join();
}

TEST(TransportTimeout, SendGivesUpWhenThePeerDoesNotRead) {
  Pair p;
  connect_pair("tcp://127.0.0.1:0", p);
  const uint64_t n = 2000000;  // 64 MB: more than any socket buffer holds
  std::vector<double> centres(3 * n), volumes(n);
  winnow_msg_mesh mesh{n, 1.0, 0.0, centres.data(), volumes.data()};
  winnow_wire_message m;
  ASSERT_EQ(winnow_wire_encode_mesh(0, &mesh, &m), WINNOW_OK);
  winnow_wire_error err{};
  auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(winnow_send_message(p.client, &m, 0.3, &err), WINNOW_ERR_TIMEOUT);
  EXPECT_LT(seconds_since(start), 3.0);
  EXPECT_TRUE(contains(err.text, "sending MESH (step 0): the peer took no data for 0.3 s")) << err.text;
}

TEST(TransportClosed, BeforeAHeader) {
  Pair p;
  connect_pair("tcp://127.0.0.1:0", p);
  winnow_socket_close(p.client);
  p.client = -1;
  winnow_wire_header h{};
  uint8_t* payload = nullptr;
  winnow_wire_error err{};
  EXPECT_EQ(winnow_receive_message(p.server, 1024, 2.0, &h, &payload, &err), WINNOW_ERR_CLOSED);
  EXPECT_TRUE(contains(err.text, "closed the connection before a message header")) << err.text;
}

TEST(TransportClosed, MidHeader) {
  TempDir dir;
  Pair p;
  connect_pair("unix:" + dir.file("mid.sock"), p);
  uint8_t partial[10] = {'W', 'I', 'N', 'W', 1, 0, 4, 0, 0, 0};
  write_raw(p.client, partial, sizeof partial);
  winnow_socket_close(p.client);
  p.client = -1;
  winnow_wire_header h{};
  uint8_t* payload = nullptr;
  winnow_wire_error err{};
  EXPECT_EQ(winnow_receive_message(p.server, 1024, 2.0, &h, &payload, &err), WINNOW_ERR_CLOSED);
  EXPECT_TRUE(contains(err.text, "after 10 of 32 header bytes")) << err.text;
}

TEST(TransportClosed, MidPayloadSaysHowManyBytesArrived) {
  Pair p;
  connect_pair("tcp://127.0.0.1:0", p);
  winnow_wire_header out{1, WINNOW_MSG_FIELDS, 0, 100, 12};
  uint8_t bytes[WINNOW_WIRE_HEADER_SIZE + 40] = {0};
  winnow_wire_encode_header(&out, bytes);
  write_raw(p.client, bytes, sizeof bytes);
  winnow_socket_close(p.client);
  p.client = -1;
  winnow_wire_header h{};
  uint8_t* payload = nullptr;
  winnow_wire_error err{};
  EXPECT_EQ(winnow_receive_message(p.server, 1024, 2.0, &h, &payload, &err), WINNOW_ERR_CLOSED);
  EXPECT_EQ(payload, nullptr);
  EXPECT_TRUE(contains(err.text, "after 72 of 132 bytes of FIELDS (step 12) had arrived")) << err.text;
}

TEST(TransportClosed, SendToAClosedPeerIsClosedNotSigpipe) {
  Pair p;
  connect_pair("tcp://127.0.0.1:0", p);
  winnow_socket_close(p.server);
  p.server = -1;
  std::vector<double> a(3 * 10000, 1.0);
  winnow_msg_mesh mesh{10000, 1.0, 0.0, a.data(), a.data()};
  winnow_wire_message m;
  ASSERT_EQ(winnow_wire_encode_mesh(2, &mesh, &m), WINNOW_OK);
  winnow_wire_error err{};
  int rc = WINNOW_OK;
  // The first send may still land in the buffers; the peer's reset ends it.
  for (int i = 0; i < 50 && rc == WINNOW_OK; ++i) rc = winnow_send_message(p.client, &m, 2.0, &err);
  EXPECT_EQ(rc, WINNOW_ERR_CLOSED) << err.text;
  EXPECT_TRUE(contains(err.text, "the peer closed the connection after")) << err.text;
  EXPECT_TRUE(contains(err.text, "bytes of MESH (step 2)")) << err.text;
}

TEST(TransportLimits, OversizedHeaderIsRefusedBeforeAllocating) {
  Pair p;
  connect_pair("tcp://127.0.0.1:0", p);
  // 2^60 bytes: malloc would fail (MEMORY) if anything tried to allocate it.
  winnow_wire_header out{1, WINNOW_MSG_RESULTS, 0, 1ull << 60, 1};
  uint8_t bytes[WINNOW_WIRE_HEADER_SIZE];
  winnow_wire_encode_header(&out, bytes);
  write_raw(p.client, bytes, sizeof bytes);
  winnow_wire_header h{};
  uint8_t* payload = nullptr;
  winnow_wire_error err{};
  EXPECT_EQ(winnow_receive_message(p.server, 1 << 20, 2.0, &h, &payload, &err), WINNOW_ERR_TOO_LARGE);
  EXPECT_EQ(payload, nullptr);
  EXPECT_TRUE(contains(err.text, "RESULTS announces a payload of 1152921504606846976 bytes")) << err.text;
}

TEST(TransportLimits, ReusedBufferGrowsOnlyWhenNeeded) {
  Pair p;
  connect_pair("tcp://127.0.0.1:0", p);
  uint8_t* buffer = nullptr;
  size_t capacity = 0;
  for (uint64_t cells : {10u, 4u, 20u}) {
    std::vector<double> a(3 * cells, 2.0);
    winnow_msg_results r{cells, 1.0, 0, a.data(), a.data(), nullptr, nullptr, 0, nullptr};
    winnow_wire_message m;
    winnow_wire_error err{};
    ASSERT_EQ(winnow_wire_encode_results(1, &r, &m), WINNOW_OK);
    ASSERT_EQ(winnow_send_message(p.client, &m, 2.0, &err), WINNOW_OK) << err.text;
    winnow_wire_header h{};
    uint8_t* before = buffer;
    ASSERT_EQ(winnow_receive_message_into(p.server, 1 << 20, 2.0, &h, &buffer, &capacity, &err), WINNOW_OK)
        << err.text;
    EXPECT_GE(capacity, h.length);
    if (cells == 4) {
      EXPECT_EQ(buffer, before) << "a smaller payload must reuse the buffer";
    }
  }
  std::free(buffer);
}
