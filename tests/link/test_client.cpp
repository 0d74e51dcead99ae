// The C client library (include/winnow/client.h) against a small fake DEM
// server written here with the wire and transport layers: the handshake
// with and without a token, the mesh, exchanges checked both ways, and
// everything a server can do wrong. The fake server listens on loopback
// only; its every wait has a timeout, so no test can hang.
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "protocol_test_support.hpp"
#include "winnow/client.h"

using winnow_test::contains;
using winnow_test::Payload;

namespace {

constexpr double kServerWait = 5.0;  // the fake server's every wait, s

// One received message on the fake server's side.
struct Msg {
  int rc = -1;
  std::string error;
  winnow_wire_header h{};
  Payload payload;
};

// What the fake server saw of one FIELDS.
struct Fields {
  int64_t step = 0;
  double density = 0, viscosity = 0, dt = 0;
  std::vector<double> u, grad_u, grad_p;
};

// What the fake server answers to FIELDS: a fixed function of them that the
// test recomputes on the client's side.
struct Answer {
  std::vector<double> eps, source, beta, vbar;
  double time = 0;
};

Answer answer_for(const Fields& f, uint64_t n) {
  Answer a;
  for (uint64_t i = 0; i < n; ++i) {
    a.eps.push_back(0.3 + 0.01 * double(i) + 0.001 * double(f.step));
    a.beta.push_back(f.density * 1000.0 + double(i));
  }
  for (uint64_t j = 0; j < 3 * n; ++j) {
    a.source.push_back(-f.grad_p[j]);
    a.vbar.push_back(0.5 * f.u[j]);
  }
  a.time = double(f.step) * f.dt;
  return a;
}

// The server end of one connection.
class Peer {
 public:
  explicit Peer(int fd) : fd_(fd) {}
  int fd() const { return fd_; }
  uint32_t granted = 0;
  uint64_t cells = 0;

  Msg receive(double timeout = kServerWait) {
    Msg m;
    uint8_t* payload = nullptr;
    winnow_wire_error err{};
    m.rc = winnow_receive_message(fd_, 1u << 26, timeout, &m.h, &payload, &err);
    m.error = err.text;
    if (payload) m.payload = Payload(payload, m.h.length);
    std::free(payload);
    return m;
  }
  // Receives and checks the type; the message for further checks.
  Msg expect(uint16_t type) {
    Msg m = receive();
    EXPECT_EQ(m.rc, WINNOW_OK) << m.error;
    EXPECT_EQ(m.h.type, type) << "got " << winnow_message_name(m.h.type);
    return m;
  }
  void send(const winnow_wire_message& m) {
    winnow_wire_error err{};
    EXPECT_EQ(winnow_send_message(fd_, &m, kServerWait, &err), WINNOW_OK) << err.text;
  }
  void welcome(uint32_t caps) {
    const std::string name = "fake-server 1.0";
    winnow_msg_welcome w{caps, name.data(), uint32_t(name.size())};
    winnow_wire_message m;
    ASSERT_EQ(winnow_wire_encode_welcome(&w, &m), WINNOW_OK);
    send(m);
  }
  void error(uint32_t code, const std::string& text) {
    winnow_msg_error e{code, text.data(), uint32_t(text.size())};
    winnow_wire_message m;
    ASSERT_EQ(winnow_wire_encode_error(&e, &m), WINNOW_OK);
    send(m);
  }
  void empty(uint16_t type, int64_t step) {
    winnow_wire_message m;
    ASSERT_EQ(winnow_wire_encode_empty(type, step, &m), WINNOW_OK);
    send(m);
  }
  void results(int64_t step, const Answer& a, uint64_t n, bool drag) {
    winnow_msg_results r{n, a.time, drag, a.eps.data(), a.source.data(), a.beta.data(), a.vbar.data(), 0, nullptr};
    winnow_wire_message m;
    ASSERT_EQ(winnow_wire_encode_results(step, &r, &m), WINNOW_OK);
    send(m);
  }

  // HELLO -> WELCOME granting what was asked of `offer`; the HELLO's
  // token and name are kept for the test.
  winnow_msg_hello hello{};
  std::string token, name;
  void handshake(uint32_t offer = WINNOW_CAP_IMPLICIT_DRAG) {
    Msg m = expect(WINNOW_MSG_HELLO);
    winnow_wire_error err{};
    ASSERT_EQ(winnow_wire_decode_hello(m.payload.data(), m.payload.size(), &hello, &err), WINNOW_OK) << err.text;
    token.assign(hello.token, hello.token_length);
    name.assign(hello.name, hello.name_length);
    granted = hello.capabilities & offer;
    welcome(granted);
  }
  // MESH -> RESULTS with the initial void fraction 0.4 + 0.01 i.
  std::vector<double> centres, volumes;
  int64_t mesh_step = -1;
  double mesh_dt = 0, mesh_t0 = 0;
  void mesh() {
    Msg m = expect(WINNOW_MSG_MESH);
    winnow_msg_mesh mesh{};
    winnow_wire_error err{};
    ASSERT_EQ(winnow_wire_decode_mesh(m.payload.data(), m.payload.size(), 1000, &mesh, &err), WINNOW_OK) << err.text;
    cells = mesh.cells;
    mesh_step = m.h.step;
    mesh_dt = mesh.time_step;
    mesh_t0 = mesh.start_time;
    centres.assign(mesh.centres, mesh.centres + 3 * cells);
    volumes.assign(mesh.volumes, mesh.volumes + cells);
    Answer a;
    a.eps.resize(cells);
    for (uint64_t i = 0; i < cells; ++i) a.eps[i] = 0.4 + 0.01 * double(i);
    a.source.assign(3 * cells, 0.0);
    a.beta.assign(cells, 0.0);
    a.vbar.assign(3 * cells, 0.0);
    a.time = 2.5;
    results(m.h.step, a, cells, granted & WINNOW_CAP_IMPLICIT_DRAG);
  }
  // Receives one FIELDS into `f`.
  Fields fields() {
    Fields f;
    Msg m = expect(WINNOW_MSG_FIELDS);
    winnow_msg_fields in{};
    winnow_wire_error err{};
    EXPECT_EQ(winnow_wire_decode_fields(m.payload.data(), m.payload.size(), 1000, &in, &err), WINNOW_OK) << err.text;
    if (m.rc != WINNOW_OK || in.cells != cells) return f;
    f.step = m.h.step;
    f.density = in.density;
    f.viscosity = in.viscosity;
    f.dt = in.time_step;
    f.u.assign(in.velocity, in.velocity + 3 * cells);
    f.grad_u.assign(in.velocity_gradient, in.velocity_gradient + 9 * cells);
    f.grad_p.assign(in.pressure_gradient, in.pressure_gradient + 3 * cells);
    return f;
  }
  // FIELDS -> RESULTS by answer_for(); the FIELDS for the test.
  Fields step() {
    Fields f = fields();
    if (f.u.empty()) return f;
    results(f.step, answer_for(f, cells), cells, granted & WINNOW_CAP_IMPLICIT_DRAG);
    return f;
  }
  // END -> END.
  void end() {
    Msg m = expect(WINNOW_MSG_END);
    empty(WINNOW_MSG_END, m.h.step);
  }

 private:
  int fd_;
};

// Listens on loopback, accepts one connection and runs `script` on it in a
// thread. join() (or the destructor) waits for the script.
class FakeServer {
 public:
  explicit FakeServer(std::function<void(Peer&)> script, const std::string& address = "tcp://127.0.0.1:0") {
    winnow_wire_error err{};
    listening_ = winnow_listen(address.c_str(), &listener_, &err) == WINNOW_OK;
    EXPECT_TRUE(listening_) << err.text;
    if (!listening_) return;
    thread_ = std::thread([this, script] {
      int fd = -1;
      winnow_wire_error aerr{};
      if (winnow_accept(&listener_, kServerWait, &fd, &aerr) != WINNOW_OK) {
        ADD_FAILURE() << "fake server: " << aerr.text;
        return;
      }
      Peer peer(fd);
      script(peer);
      winnow_socket_close(fd);
    });
  }
  ~FakeServer() {
    join();
    winnow_listener_close(&listener_);
  }
  FakeServer(const FakeServer&) = delete;
  FakeServer& operator=(const FakeServer&) = delete;
  const char* address() const { return listener_.text; }
  void join() {
    if (thread_.joinable()) thread_.join();
  }

 private:
  winnow_listener listener_{};
  bool listening_ = false;
  std::thread thread_;
};

// A small mesh and fluid fields for it, distinct in every element.
struct Case {
  int64_t n = 4;
  std::vector<double> centres, volumes, u, grad_u, grad_p;
  explicit Case(int64_t cells = 4) : n(cells) {
    for (int64_t i = 0; i < 3 * n; ++i) {
      centres.push_back(0.01 * double(i));
      u.push_back(1.0 + 0.1 * double(i));
      grad_p.push_back(-9.81 * 1.2 + double(i));
    }
    for (int64_t i = 0; i < n; ++i) volumes.push_back(1e-6 * double(i + 1));
    for (int64_t i = 0; i < 9 * n; ++i) grad_u.push_back(0.001 * double(i) - 0.01);
  }
};

// Client-side output arrays, NaN-filled so that unwritten elements show.
struct Out {
  std::vector<double> eps, source, beta, vbar;
  explicit Out(int64_t n) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    eps.assign(n, nan);
    source.assign(3 * n, nan);
    beta.assign(n, nan);
    vbar.assign(3 * n, nan);
  }
};

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The client tests: the developer's own WINNOW_TOKEN / WINNOW_TOKEN_FILE
// must not leak in, and tests that set them get them restored.
class Client : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* name : {"WINNOW_TOKEN", "WINNOW_TOKEN_FILE"}) {
      const char* v = std::getenv(name);
      saved_.push_back({name, v ? std::optional<std::string>(v) : std::nullopt});
      unsetenv(name);
    }
    winnow_options_init(&options);
    options.timeout_seconds = 5.0;
  }
  void TearDown() override {
    for (auto& [name, value] : saved_) {
      if (value)
        setenv(name.c_str(), value->c_str(), 1);
      else
        unsetenv(name.c_str());
    }
  }

  int connect(const FakeServer& server) { return winnow_connect(server.address(), &options, &client); }
  int send_mesh(const Case& c, Out& out, int64_t step = 0) {
    return winnow_send_mesh(client, step, c.n, c.centres.data(), c.volumes.data(), 1e-3, 0.5, out.eps.data());
  }
  int exchange(const Case& c, Out& out, int64_t step, bool want_drag = true) {
    return winnow_exchange(client, step, 1.2, 1.8e-5, 1e-3, c.u.data(), c.grad_u.data(), c.grad_p.data(),
                           out.eps.data(), out.source.data(), want_drag ? out.beta.data() : nullptr,
                           want_drag ? out.vbar.data() : nullptr);
  }
  std::string error() const { return winnow_last_error(client); }

  winnow_options options{};
  winnow_client* client = nullptr;

 private:
  std::vector<std::pair<std::string, std::optional<std::string>>> saved_;
};

}  // namespace

// ---- handshake -------------------------------------------------------------

TEST_F(Client, HandshakeWithTokenAndClose) {
  FakeServer server([](Peer& p) {
    p.handshake();
    p.end();
  });
  options.token = "s3cret";
  options.client_name = "test-cfd";
  ASSERT_EQ(connect(server), WINNOW_OK) << error();
  EXPECT_EQ(winnow_capabilities(client), WINNOW_CAP_IMPLICIT_DRAG);
  EXPECT_STREQ(winnow_last_error(client), "");
  EXPECT_EQ(winnow_close(client), WINNOW_OK);
  server.join();
}

TEST_F(Client, HelloCarriesTokenNamePartsAndCapabilities) {
  Peer* seen = nullptr;
  std::string token, name;
  winnow_msg_hello hello{};
  FakeServer server([&](Peer& p) {
    p.handshake(0);  // grants nothing
    token = p.token;
    name = p.name;
    hello = p.hello;
    seen = &p;
    p.end();
  });
  options.token = "s3cret";
  options.client_name = "rank-2";
  options.part = 2;
  options.parts = 4;
  options.capabilities = WINNOW_CAP_IMPLICIT_DRAG | 0x40u;
  ASSERT_EQ(connect(server), WINNOW_OK) << error();
  EXPECT_EQ(winnow_capabilities(client), 0u);
  EXPECT_EQ(winnow_close(client), WINNOW_OK);
  server.join();
  ASSERT_NE(seen, nullptr);
  EXPECT_EQ(token, "s3cret");
  EXPECT_EQ(name, "rank-2");
  EXPECT_EQ(hello.part, 2u);
  EXPECT_EQ(hello.parts, 4u);
  EXPECT_EQ(hello.capabilities, WINNOW_CAP_IMPLICIT_DRAG | 0x40u);
}

TEST_F(Client, WrongTokenIsAuthWithTheServersWords) {
  const std::string words = "wrong token: the HELLO's token does not match the server's WINNOW_TOKEN";
  FakeServer server([&](Peer& p) {
    Msg m = p.expect(WINNOW_MSG_HELLO);
    winnow_msg_hello hello{};
    winnow_wire_decode_hello(m.payload.data(), m.payload.size(), &hello, nullptr);
    EXPECT_EQ(std::string(hello.token, hello.token_length), "guess");
    p.error(WINNOW_ERR_AUTH, words);
  });
  options.token = "guess";
  EXPECT_EQ(connect(server), WINNOW_ERR_AUTH);
  ASSERT_NE(client, nullptr);
  EXPECT_EQ(error(), "server: " + words);
  EXPECT_EQ(winnow_close(client), WINNOW_OK);
}

TEST_F(Client, MissingTokenIsAuth) {
  FakeServer server([](Peer& p) {
    Msg m = p.expect(WINNOW_MSG_HELLO);
    winnow_msg_hello hello{};
    winnow_wire_decode_hello(m.payload.data(), m.payload.size(), &hello, nullptr);
    EXPECT_EQ(hello.token_length, 0u);
    p.error(WINNOW_ERR_AUTH, "this server requires a token (WINNOW_TOKEN)");
  });
  EXPECT_EQ(connect(server), WINNOW_ERR_AUTH);
  EXPECT_TRUE(contains(error(), "server: this server requires a token")) << error();
  winnow_close(client);
}

TEST_F(Client, TokenFromEnvironment) {
  std::string token;
  FakeServer server([&](Peer& p) {
    p.handshake();
    token = p.token;
    p.end();
  });
  setenv("WINNOW_TOKEN", "from-env", 1);
  setenv("WINNOW_TOKEN_FILE", "/nonexistent/ignored", 1);  // WINNOW_TOKEN wins
  ASSERT_EQ(connect(server), WINNOW_OK) << error();
  EXPECT_EQ(winnow_close(client), WINNOW_OK);
  server.join();
  EXPECT_EQ(token, "from-env");
}

TEST_F(Client, TokenFromFileWithTrailingNewlineDropped) {
  char path[] = "/tmp/winnow-token-XXXXXX";
  int fd = mkstemp(path);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(write(fd, "from-file\n", 10), 10);
  close(fd);
  std::string token;
  FakeServer server([&](Peer& p) {
    p.handshake();
    token = p.token;
    p.end();
  });
  setenv("WINNOW_TOKEN_FILE", path, 1);
  ASSERT_EQ(connect(server), WINNOW_OK) << error();
  EXPECT_EQ(winnow_close(client), WINNOW_OK);
  server.join();
  unlink(path);
  EXPECT_EQ(token, "from-file");
}

TEST_F(Client, UnreadableTokenFileIsAnErrorBeforeConnecting) {
  setenv("WINNOW_TOKEN_FILE", "/nonexistent/winnow-token", 1);
  // Nothing listens at this address: the token is checked first.
  EXPECT_EQ(winnow_connect("tcp://127.0.0.1:1", &options, &client), WINNOW_ERR_ARGUMENT);
  EXPECT_TRUE(contains(error(), "cannot read the token file \"/nonexistent/winnow-token\"")) << error();
  EXPECT_TRUE(contains(error(), "WINNOW_TOKEN_FILE")) << error();
  EXPECT_EQ(winnow_close(client), WINNOW_OK);
}

TEST_F(Client, VersionErrorFromServer) {
  FakeServer server([](Peer& p) {
    p.expect(WINNOW_MSG_HELLO);
    p.error(WINNOW_ERR_VERSION, "this server speaks protocol versions 1");
  });
  EXPECT_EQ(connect(server), WINNOW_ERR_VERSION);
  EXPECT_EQ(error(), "server: this server speaks protocol versions 1");
  winnow_close(client);
}

TEST_F(Client, ServerSpeakingVersion2IsRefused) {
  FakeServer server([](Peer& p) {
    p.expect(WINNOW_MSG_HELLO);
    winnow_wire_header h{2, WINNOW_MSG_WELCOME, 0, 0, 0};
    uint8_t bytes[WINNOW_WIRE_HEADER_SIZE];
    winnow_wire_encode_header(&h, bytes);
    ASSERT_EQ(send(p.fd(), bytes, sizeof bytes, MSG_NOSIGNAL), ssize_t(sizeof bytes));
    Msg m = p.receive();  // the client answers with an ERROR (code 7)
    EXPECT_EQ(m.h.type, WINNOW_MSG_ERROR);
  });
  EXPECT_EQ(connect(server), WINNOW_ERR_VERSION);
  EXPECT_TRUE(contains(error(), "waiting for WELCOME: protocol version 2")) << error();
  winnow_close(client);
}

TEST_F(Client, ConnectOverUnixSocket) {
  char dir[] = "/tmp/winnow-client-XXXXXX";
  ASSERT_NE(mkdtemp(dir), nullptr);
  std::string address = std::string("unix:") + dir + "/dem.sock";
  {
    FakeServer server(
        [](Peer& p) {
          p.handshake();
          p.end();
        },
        address);
    ASSERT_EQ(winnow_connect(address.c_str(), &options, &client), WINNOW_OK) << error();
    EXPECT_EQ(winnow_close(client), WINNOW_OK);
  }
  rmdir(dir);
}

TEST_F(Client, NothingListeningIsConnect) {
  winnow_listener l{};
  ASSERT_EQ(winnow_listen("tcp://127.0.0.1:0", &l, nullptr), WINNOW_OK);
  std::string address = l.text;
  winnow_listener_close(&l);
  EXPECT_EQ(winnow_connect(address.c_str(), &options, &client), WINNOW_ERR_CONNECT);
  ASSERT_NE(client, nullptr);
  EXPECT_TRUE(contains(error(), "cannot connect to " + address)) << error();
  EXPECT_EQ(winnow_close(client), WINNOW_OK);
}

// ---- mesh and exchanges ----------------------------------------------------------

TEST_F(Client, MeshGivesTheInitialVoidFraction) {
  std::vector<double> centres, volumes;
  int64_t step = -1;
  double dt = 0, t0 = 0;
  FakeServer server([&](Peer& p) {
    p.handshake();
    p.mesh();
    centres = p.centres;
    volumes = p.volumes;
    step = p.mesh_step;
    dt = p.mesh_dt;
    t0 = p.mesh_t0;
    p.end();
  });
  ASSERT_EQ(connect(server), WINNOW_OK) << error();
  Case c(5);
  Out out(c.n);
  ASSERT_EQ(send_mesh(c, out, 7), WINNOW_OK) << error();
  for (int64_t i = 0; i < c.n; ++i) EXPECT_EQ(out.eps[i], 0.4 + 0.01 * double(i)) << i;
  EXPECT_EQ(winnow_server_time(client), 2.5);
  EXPECT_EQ(winnow_close(client), WINNOW_OK);
  server.join();
  EXPECT_EQ(centres, c.centres);
  EXPECT_EQ(volumes, c.volumes);
  EXPECT_EQ(step, 7);
  EXPECT_EQ(dt, 1e-3);
  EXPECT_EQ(t0, 0.5);
}

namespace {

// The fields of step k as the fixture's exchange() sends them.
Fields fields_of_step(const Case& c, int64_t k) {
  Fields f;
  f.step = k;
  f.density = 1.2;
  f.dt = 1e-3;
  f.u = c.u;
  f.grad_p = c.grad_p;
  return f;
}

// The outputs hold the fake server's answer to step k's fields.
void expect_answer_of_step(const Case& c, const Out& out, int64_t k) {
  const Answer want = answer_for(fields_of_step(c, k), c.n);
  EXPECT_EQ(out.eps, want.eps) << "step " << k;
  EXPECT_EQ(out.source, want.source) << "step " << k;
  EXPECT_EQ(out.beta, want.beta) << "step " << k;
  EXPECT_EQ(out.vbar, want.vbar) << "step " << k;
}

}  // namespace

TEST_F(Client, ThreeExchangesCheckedBothWays) {
  std::vector<Fields> seen;
  FakeServer server([&](Peer& p) {
    p.handshake();
    p.mesh();
    for (int k = 0; k < 3; ++k) seen.push_back(p.step());
    p.end();
  });
  ASSERT_EQ(connect(server), WINNOW_OK) << error();
  Case c(6);
  Out out(c.n);
  ASSERT_EQ(send_mesh(c, out), WINNOW_OK) << error();
  for (int64_t k = 1; k <= 3; ++k) {
    for (auto& v : c.u) v += 0.5;  // different fields every step
    ASSERT_EQ(exchange(c, out, k), WINNOW_OK) << error();
    expect_answer_of_step(c, out, k);
    EXPECT_EQ(winnow_server_time(client), answer_for(fields_of_step(c, k), c.n).time);
  }
  EXPECT_EQ(winnow_close(client), WINNOW_OK) << error();
  server.join();
  ASSERT_EQ(seen.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(seen[k].step, k + 1);
    EXPECT_EQ(seen[k].density, 1.2);
    EXPECT_EQ(seen[k].viscosity, 1.8e-5);
    EXPECT_EQ(seen[k].dt, 1e-3);
    EXPECT_EQ(seen[k].grad_u, c.grad_u);
    EXPECT_EQ(seen[k].grad_p, c.grad_p);
  }
  EXPECT_EQ(seen[2].u, c.u);
}

// The struct call (winnow_exchange_fields) sends what the positional one
// sends and fills what it fills, against the fake server's known answer; a
// NULL struct is an argument error that leaves the client usable.
TEST_F(Client, ExchangeWithNamedArraysIsThePositionalCall) {
  std::vector<Fields> seen;
  FakeServer server([&](Peer& p) {
    p.handshake();
    p.mesh();
    for (int k = 0; k < 2; ++k) seen.push_back(p.step());
    p.end();
  });
  ASSERT_EQ(connect(server), WINNOW_OK) << error();
  Case c(5);
  Out out(c.n);
  ASSERT_EQ(send_mesh(c, out), WINNOW_OK) << error();
  winnow_fields in;
  winnow_fields_init(&in);
  EXPECT_EQ(in.velocity, nullptr);
  EXPECT_EQ(in.density, 0.0);
  in.density = 1.2;
  in.viscosity = 1.8e-5;
  in.time_step = 1e-3;
  in.velocity = c.u.data();
  in.velocity_gradient = c.grad_u.data();
  in.pressure_gradient = c.grad_p.data();
  winnow_results results;
  winnow_results_init(&results);
  EXPECT_EQ(results.source, nullptr);
  results.void_fraction = out.eps.data();
  results.source = out.source.data();
  results.drag_coefficient = out.beta.data();
  results.particle_velocity = out.vbar.data();
  EXPECT_EQ(winnow_exchange_fields(client, 1, nullptr, &results), WINNOW_ERR_ARGUMENT);
  EXPECT_TRUE(contains(error(), "the fields struct is NULL")) << error();
  EXPECT_EQ(winnow_exchange_fields(client, 1, &in, nullptr), WINNOW_ERR_ARGUMENT);
  EXPECT_TRUE(contains(error(), "the results struct is NULL")) << error();
  for (int64_t k = 1; k <= 2; ++k) {
    for (auto& v : c.u) v += 0.25;
    ASSERT_EQ(winnow_exchange_fields(client, k, &in, &results), WINNOW_OK) << error();
    expect_answer_of_step(c, out, k);
  }
  EXPECT_EQ(winnow_close(client), WINNOW_OK) << error();
  server.join();
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[1].step, 2);
  EXPECT_EQ(seen[1].viscosity, 1.8e-5);
  EXPECT_EQ(seen[1].u, c.u);
  EXPECT_EQ(seen[1].grad_u, c.grad_u);
  EXPECT_EQ(seen[1].grad_p, c.grad_p);
}

TEST_F(Client, ExchangeWithoutImplicitDrag) {
  FakeServer server([&](Peer& p) {
    p.handshake(0);
    p.mesh();
    p.step();
    p.end();
  });
  ASSERT_EQ(connect(server), WINNOW_OK) << error();
  Case c(3);
  Out out(c.n);
  ASSERT_EQ(send_mesh(c, out), WINNOW_OK) << error();
  ASSERT_EQ(exchange(c, out, 1), WINNOW_OK) << error();
  EXPECT_TRUE(std::isnan(out.beta[0])) << "no drag arrays were granted, none may be written";
  EXPECT_EQ(out.source[0], -c.grad_p[0]);
  EXPECT_EQ(winnow_close(client), WINNOW_OK);
}

TEST_F(Client, DragOutputsMayBeNull) {
  FakeServer server([&](Peer& p) {
    p.handshake();
    p.mesh();
    p.step();
    p.end();
  });
  ASSERT_EQ(connect(server), WINNOW_OK) << error();
  Case c(2);
  Out out(c.n);
  ASSERT_EQ(winnow_send_mesh(client, 0, c.n, c.centres.data(), c.volumes.data(), 1e-3, 0.0, nullptr), WINNOW_OK)
      << error();
  ASSERT_EQ(exchange(c, out, 1, false), WINNOW_OK) << error();
  EXPECT_EQ(winnow_close(client), WINNOW_OK);
}

TEST_F(Client, NewMeshBetweenSteps) {
  uint64_t second_cells = 0;
  int64_t second_step = -1;
  FakeServer server([&](Peer& p) {
    p.handshake();
    p.mesh();
    p.step();
    p.mesh();
    second_cells = p.cells;
    second_step = p.mesh_step;
    p.step();
    p.end();
  });
  ASSERT_EQ(connect(server), WINNOW_OK) << error();
  Case c(4), bigger(7);
  Out out(c.n), out2(bigger.n);
  ASSERT_EQ(send_mesh(c, out), WINNOW_OK) << error();
  ASSERT_EQ(exchange(c, out, 1), WINNOW_OK) << error();
  EXPECT_EQ(send_mesh(bigger, out2, 2), WINNOW_ERR_ARGUMENT);  // a new mesh applies from the last step
  EXPECT_TRUE(contains(error(), "the last step, 1")) << error();
  ASSERT_EQ(send_mesh(bigger, out2, 1), WINNOW_OK) << error();
  ASSERT_EQ(exchange(bigger, out2, 2), WINNOW_OK) << error();
  EXPECT_EQ(out2.eps[6], 0.3 + 0.06 + 0.002);
  EXPECT_EQ(winnow_close(client), WINNOW_OK);
  server.join();
  EXPECT_EQ(second_cells, 7u);
  EXPECT_EQ(second_step, 1);
}

TEST_F(Client, RequestOutput) {
  std::vector<int64_t> output_steps;
  FakeServer server([&](Peer& p) {
    p.handshake();
    p.mesh();
    p.step();
    output_steps.push_back(p.expect(WINNOW_MSG_OUTPUT).h.step);
    p.end();
  });
  ASSERT_EQ(connect(server), WINNOW_OK) << error();
  Case c;
  Out out(c.n);
  ASSERT_EQ(send_mesh(c, out), WINNOW_OK) << error();
  ASSERT_EQ(exchange(c, out, 1), WINNOW_OK) << error();
  EXPECT_EQ(winnow_request_output(client, 0), WINNOW_ERR_ARGUMENT);
  EXPECT_TRUE(contains(error(), "after step 1")) << error();
  ASSERT_EQ(winnow_request_output(client, 1), WINNOW_OK) << error();
  EXPECT_EQ(winnow_close(client), WINNOW_OK);
  server.join();
  EXPECT_EQ(output_steps, std::vector<int64_t>{1});
}

// ---- the server failing -----------------------------------------------------

TEST_F(Client, ServerErrorMidStepGivesItsCodeAndWords) {
  FakeServer server([](Peer& p) {
    p.handshake();
    p.mesh();
    p.step();
    p.fields();
    p.error(WINNOW_ERR_DATA, "FIELDS of step 2: velocity of cell 3 is NaN");
  });
  ASSERT_EQ(connect(server), WINNOW_OK) << error();
  Case c;
  Out out(c.n);
  ASSERT_EQ(send_mesh(c, out), WINNOW_OK) << error();
  ASSERT_EQ(exchange(c, out, 1), WINNOW_OK) << error();
  EXPECT_EQ(exchange(c, out, 2), WINNOW_ERR_DATA);
  EXPECT_EQ(error(), "server: FIELDS of step 2: velocity of cell 3 is NaN");
  // The connection is unusable now, and says why.
  EXPECT_EQ(exchange(c, out, 3), WINNOW_ERR_ARGUMENT);
  EXPECT_TRUE(contains(error(), "unusable")) << error();
  EXPECT_TRUE(contains(error(), "velocity of cell 3 is NaN")) << error();
  EXPECT_EQ(winnow_close(client), WINNOW_OK);
}

TEST_F(Client, UnknownServerErrorCodeIsServer) {
  FakeServer server([](Peer& p) {
    p.handshake();
    p.expect(WINNOW_MSG_MESH);
    p.error(99, "out of GPU memory for 4 cells");
  });
  ASSERT_EQ(connect(server), WINNOW_OK) << error();
  Case c;
  Out out(c.n);
  EXPECT_EQ(send_mesh(c, out), WINNOW_ERR_SERVER);
  EXPECT_EQ(error(), "server: out of GPU memory for 4 cells");
  EXPECT_EQ(winnow_close(client), WINNOW_OK);
}

TEST_F(Client, ServerVanishingMidStepIsClosedNamingTheStep) {
  FakeServer server([](Peer& p) {
    p.handshake();
    p.mesh();
    p.fields();  // and goes away without RESULTS
  });
  ASSERT_EQ(connect(server), WINNOW_OK) << error();
  Case c;
  Out out(c.n);
  ASSERT_EQ(send_mesh(c, out), WINNOW_OK) << error();
  EXPECT_EQ(exchange(c, out, 1), WINNOW_ERR_CLOSED);
  EXPECT_EQ(winnow_server_ended(client), 0);  // vanished: not a clean end
  EXPECT_TRUE(contains(error(), "closed the connection while the client waited for RESULTS of step 1")) << error();
  EXPECT_TRUE(contains(error(), "before a message header")) << error();
  EXPECT_EQ(winnow_close(client), WINNOW_OK);
}

TEST_F(Client, ServerDyingMidResultsSaysHowMuchArrived) {
  FakeServer server([](Peer& p) {
    p.handshake();
    p.mesh();
    Fields f = p.fields();
    // A RESULTS header and half of its payload, then nothing.
    winnow_wire_header h{1, WINNOW_MSG_RESULTS, WINNOW_RESULTS_FLAG_IMPLICIT_DRAG, winnow_wire_results_size(4, 1),
                         f.step};
    std::vector<uint8_t> bytes(WINNOW_WIRE_HEADER_SIZE + 100, 0);
    winnow_wire_encode_header(&h, bytes.data());
    ASSERT_EQ(send(p.fd(), bytes.data(), bytes.size(), MSG_NOSIGNAL), ssize_t(bytes.size()));
  });
  ASSERT_EQ(connect(server), WINNOW_OK) << error();
  Case c;
  Out out(c.n);
  ASSERT_EQ(send_mesh(c, out), WINNOW_OK) << error();
  EXPECT_EQ(exchange(c, out, 1), WINNOW_ERR_CLOSED);
  EXPECT_TRUE(contains(error(), "RESULTS of step 1")) << error();
  EXPECT_TRUE(contains(error(), "after 132 of 304 bytes of RESULTS (step 1)")) << error();
  winnow_close(client);
}

TEST_F(Client, TimeoutInTheConfiguredTime) {
  Msg after;
  FakeServer server([&](Peer& p) {
    p.handshake();
    p.mesh();
    p.fields();
    after = p.receive();  // silent until the client gives up and says so
  });
  options.timeout_seconds = 0.4;
  ASSERT_EQ(connect(server), WINNOW_OK) << error();
  Case c;
  Out out(c.n);
  ASSERT_EQ(send_mesh(c, out), WINNOW_OK) << error();
  auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(exchange(c, out, 1), WINNOW_ERR_TIMEOUT);
  double took = seconds_since(start);
  EXPECT_GE(took, 0.39);
  EXPECT_LT(took, 2.0);
  EXPECT_TRUE(contains(error(), "timed out after 0.4 s waiting for RESULTS of step 1")) << error();
  EXPECT_EQ(winnow_close(client), WINNOW_OK);
  server.join();
  EXPECT_EQ(after.rc, WINNOW_OK) << after.error;
  EXPECT_EQ(after.h.type, WINNOW_MSG_ERROR);
}

TEST_F(Client, ConnectTimesOutWithoutWelcome) {
  FakeServer server([](Peer& p) {
    p.expect(WINNOW_MSG_HELLO);
    p.receive();  // never answers; waits for the client to leave
  });
  options.timeout_seconds = 0.3;
  auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(connect(server), WINNOW_ERR_TIMEOUT);
  EXPECT_LT(seconds_since(start), 2.0);
  EXPECT_TRUE(contains(error(), "waiting for WELCOME")) << error();
  winnow_close(client);
}

TEST_F(Client, UnexpectedMessageNamesWhatWasExpected) {
  Msg after;
  FakeServer server([&](Peer& p) {
    p.handshake();
    p.mesh();
    p.fields();
    p.welcome(0);  // in place of RESULTS
    after = p.receive();
  });
  ASSERT_EQ(connect(server), WINNOW_OK) << error();
  Case c;
  Out out(c.n);
  ASSERT_EQ(send_mesh(c, out), WINNOW_OK) << error();
  EXPECT_EQ(exchange(c, out, 1), WINNOW_ERR_PROTOCOL);
  EXPECT_EQ(error(), "expected RESULTS of step 1 from the server, got WELCOME (step 0)");
  winnow_close(client);
  server.join();
  EXPECT_EQ(after.h.type, WINNOW_MSG_ERROR);  // the client told the server why it left
}

// A RESULTS that does not fit the mesh or the step: what the fake server
// sends in place of the right one, and what the client must say.
struct BadResults {
  const char* name;
  uint64_t cells;
  int64_t step_offset;
  bool drag;
  int code;
  const char* words;
};

// Test names, not bytes, in ctest's listing.
void PrintTo(const BadResults& b, std::ostream* os) { *os << b.name; }

class ClientBadResults : public Client, public ::testing::WithParamInterface<BadResults> {};

TEST_P(ClientBadResults, AreRefused) {
  const BadResults bad = GetParam();
  FakeServer server([&](Peer& p) {
    p.handshake();
    p.mesh();
    Fields f = p.fields();
    Answer a;
    a.eps.assign(bad.cells, 0.5);
    a.source.assign(3 * bad.cells, 0.0);
    a.beta.assign(bad.cells, 0.0);
    a.vbar.assign(3 * bad.cells, 0.0);
    p.results(f.step + bad.step_offset, a, bad.cells, bad.drag);
    p.receive();
  });
  ASSERT_EQ(connect(server), WINNOW_OK) << error();
  Case c(4);
  Out out(c.n);
  ASSERT_EQ(send_mesh(c, out), WINNOW_OK) << error();
  EXPECT_EQ(exchange(c, out, 1), bad.code);
  EXPECT_TRUE(contains(error(), bad.words)) << error();
  winnow_close(client);
}

INSTANTIATE_TEST_SUITE_P(
    Client, ClientBadResults,
    ::testing::Values(BadResults{"FewerCells", 3, 0, true, WINNOW_ERR_DATA, "RESULTS of step 1 carry 3 cells, but the mesh has 4"},
                      BadResults{"MoreCells", 5, 0, true, WINNOW_ERR_DATA, "carry 5 cells, but the mesh has 4"},
                      BadResults{"WrongStep", 4, 1, true, WINNOW_ERR_PROTOCOL,
                                 "expected RESULTS of step 1 from the server, got RESULTS (step 2)"},
                      BadResults{"MissingDragArrays", 4, 0, false, WINNOW_ERR_PROTOCOL,
                                 "lack the implicit-drag arrays, but the server granted IMPLICIT_DRAG"}),
    [](const ::testing::TestParamInfo<BadResults>& info) { return std::string(info.param.name); });

TEST_F(Client, ServerEndingTheRunInPlaceOfResults) {
  Msg after;
  FakeServer server([&](Peer& p) {
    p.handshake();
    p.mesh();
    p.fields();
    p.empty(WINNOW_MSG_END, 1);
    after = p.receive();  // the client must not send END again: it just closes
  });
  ASSERT_EQ(connect(server), WINNOW_OK) << error();
  Case c;
  Out out(c.n);
  ASSERT_EQ(send_mesh(c, out), WINNOW_OK) << error();
  EXPECT_EQ(exchange(c, out, 1), WINNOW_ERR_CLOSED);
  EXPECT_TRUE(contains(error(), "the server ended the run (END, step 1) in place of RESULTS of step 1")) << error();
  EXPECT_EQ(winnow_server_ended(client), 1);
  EXPECT_EQ(winnow_close(client), WINNOW_OK);
  server.join();
  EXPECT_EQ(after.rc, WINNOW_ERR_CLOSED) << after.error;
}

TEST_F(Client, CloseToleratesAServerThatJustCloses) {
  FakeServer server([](Peer& p) {
    p.handshake();
    p.expect(WINNOW_MSG_END);  // and closes without answering
  });
  ASSERT_EQ(connect(server), WINNOW_OK) << error();
  EXPECT_EQ(winnow_close(client), WINNOW_OK);
}

TEST_F(Client, CloseReportsAServerErrorToEnd) {
  FakeServer server([](Peer& p) {
    p.handshake();
    p.expect(WINNOW_MSG_END);
    p.error(WINNOW_ERR_SERVER, "cannot write the checkpoint: disk full");
  });
  ASSERT_EQ(connect(server), WINNOW_OK) << error();
  EXPECT_EQ(winnow_close(client), WINNOW_ERR_SERVER);
}

// ---- arguments ----------------------------------------------------------------

TEST_F(Client, ArgumentErrorsAreReportedAndLeaveTheClientUsable) {
  FakeServer server([](Peer& p) {
    p.handshake();
    p.mesh();
    p.step();
    p.end();
  });
  ASSERT_EQ(connect(server), WINNOW_OK) << error();
  Case c;
  Out out(c.n);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(exchange(c, out, 1), WINNOW_ERR_ARGUMENT);
  EXPECT_TRUE(contains(error(), "no mesh yet")) << error();
  EXPECT_EQ(winnow_send_mesh(client, 0, 0, c.centres.data(), c.volumes.data(), 1e-3, 0, nullptr), WINNOW_ERR_ARGUMENT);
  EXPECT_TRUE(contains(error(), "n is 0")) << error();
  EXPECT_EQ(winnow_send_mesh(client, 0, -3, c.centres.data(), c.volumes.data(), 1e-3, 0, nullptr), WINNOW_ERR_ARGUMENT);
  EXPECT_EQ(winnow_send_mesh(client, 0, c.n, nullptr, c.volumes.data(), 1e-3, 0, nullptr), WINNOW_ERR_ARGUMENT);
  EXPECT_TRUE(contains(error(), "centres array is NULL")) << error();
  EXPECT_EQ(winnow_send_mesh(client, 0, c.n, c.centres.data(), nullptr, 1e-3, 0, nullptr), WINNOW_ERR_ARGUMENT);
  EXPECT_TRUE(contains(error(), "volumes array is NULL")) << error();
  for (double dt : {0.0, -1e-3, nan, inf}) {
    EXPECT_EQ(winnow_send_mesh(client, 0, c.n, c.centres.data(), c.volumes.data(), dt, 0, nullptr), WINNOW_ERR_ARGUMENT)
        << dt;
    EXPECT_TRUE(contains(error(), "time_step is")) << error();
  }
  EXPECT_EQ(winnow_send_mesh(client, -1, c.n, c.centres.data(), c.volumes.data(), 1e-3, 0, nullptr), WINNOW_ERR_ARGUMENT);
  EXPECT_EQ(winnow_send_mesh(client, 0, c.n, c.centres.data(), c.volumes.data(), 1e-3, nan, nullptr), WINNOW_ERR_ARGUMENT);
  ASSERT_EQ(send_mesh(c, out), WINNOW_OK) << error();
  EXPECT_EQ(exchange(c, out, 2), WINNOW_ERR_ARGUMENT);
  EXPECT_TRUE(contains(error(), "step is 2, but the next step is 1")) << error();
  EXPECT_EQ(exchange(c, out, 0), WINNOW_ERR_ARGUMENT);
  const double* u = c.u.data();
  EXPECT_EQ(winnow_exchange(client, 1, 1.2, 1.8e-5, 1e-3, nullptr, c.grad_u.data(), c.grad_p.data(), out.eps.data(),
                            out.source.data(), nullptr, nullptr),
            WINNOW_ERR_ARGUMENT);
  EXPECT_TRUE(contains(error(), "velocity array is NULL")) << error();
  EXPECT_EQ(winnow_exchange(client, 1, 1.2, 1.8e-5, 1e-3, u, c.grad_u.data(), c.grad_p.data(), out.eps.data(), nullptr,
                            nullptr, nullptr),
            WINNOW_ERR_ARGUMENT);
  EXPECT_TRUE(contains(error(), "source array is NULL")) << error();
  EXPECT_EQ(winnow_exchange(client, 1, 0.0, 1.8e-5, 1e-3, u, c.grad_u.data(), c.grad_p.data(), out.eps.data(),
                            out.source.data(), nullptr, nullptr),
            WINNOW_ERR_ARGUMENT);
  EXPECT_TRUE(contains(error(), "density is 0")) << error();
  EXPECT_EQ(winnow_exchange(client, 1, 1.2, nan, 1e-3, u, c.grad_u.data(), c.grad_p.data(), out.eps.data(),
                            out.source.data(), nullptr, nullptr),
            WINNOW_ERR_ARGUMENT);
  EXPECT_TRUE(contains(error(), "viscosity is nan")) << error();
  EXPECT_EQ(winnow_exchange(client, 1, 1.2, 1.8e-5, -inf, u, c.grad_u.data(), c.grad_p.data(), out.eps.data(),
                            out.source.data(), nullptr, nullptr),
            WINNOW_ERR_ARGUMENT);
  EXPECT_TRUE(contains(error(), "time_step is -inf")) << error();
  // None of that was sent: the run goes on.
  ASSERT_EQ(exchange(c, out, 1), WINNOW_OK) << error();
  EXPECT_STREQ(winnow_last_error(client), "");
  EXPECT_EQ(winnow_close(client), WINNOW_OK);
}

TEST_F(Client, BadOptionsAndNullClients) {
  const char* address = "tcp://127.0.0.1:1";  // never reached
  options.timeout_seconds = 0;
  EXPECT_EQ(winnow_connect(address, &options, &client), WINNOW_ERR_ARGUMENT);
  EXPECT_TRUE(contains(error(), "timeout_seconds is 0")) << error();
  winnow_close(client);
  winnow_options_init(&options);
  options.part = 2;
  options.parts = 2;
  EXPECT_EQ(winnow_connect(address, &options, &client), WINNOW_ERR_ARGUMENT);
  EXPECT_TRUE(contains(error(), "need 0 <= part < parts")) << error();
  winnow_close(client);
  winnow_options_init(&options);
  options.max_cells = 0;
  EXPECT_EQ(winnow_connect(address, &options, &client), WINNOW_ERR_ARGUMENT);
  winnow_close(client);
  std::string long_name(300, 'n');
  winnow_options_init(&options);
  options.client_name = long_name.c_str();
  EXPECT_EQ(winnow_connect(address, &options, &client), WINNOW_ERR_ARGUMENT);
  EXPECT_TRUE(contains(error(), "client_name is 300 bytes")) << error();
  winnow_close(client);
  EXPECT_EQ(winnow_connect(nullptr, nullptr, &client), WINNOW_ERR_ARGUMENT);
  EXPECT_TRUE(contains(error(), "address is NULL")) << error();
  winnow_close(client);
  EXPECT_EQ(winnow_connect("http://x:1", nullptr, &client), WINNOW_ERR_ARGUMENT);
  EXPECT_TRUE(contains(error(), "unknown scheme")) << error();
  winnow_close(client);
  EXPECT_EQ(winnow_connect(address, nullptr, nullptr), WINNOW_ERR_ARGUMENT);

  double x = 0;
  EXPECT_EQ(winnow_send_mesh(nullptr, 0, 1, &x, &x, 1, 0, &x), WINNOW_ERR_ARGUMENT);
  EXPECT_EQ(winnow_exchange(nullptr, 1, 1, 1, 1, &x, &x, &x, &x, &x, &x, &x), WINNOW_ERR_ARGUMENT);
  EXPECT_EQ(winnow_request_output(nullptr, 0), WINNOW_ERR_ARGUMENT);
  EXPECT_EQ(winnow_capabilities(nullptr), 0u);
  EXPECT_EQ(winnow_server_time(nullptr), 0.0);
  EXPECT_EQ(winnow_server_ended(nullptr), 0);
  EXPECT_GT(std::string(winnow_last_error(nullptr)).size(), 0u);
  EXPECT_EQ(winnow_close(nullptr), WINNOW_OK);
}

// winnow_version() is the project's version, as CMake's project() sets it
// (WINNOW_PROJECT_VERSION is handed to this test from the same place).
TEST(ClientVersion, IsTheProjectVersion) {
  ASSERT_NE(winnow_version(), nullptr);
  EXPECT_STREQ(winnow_version(), WINNOW_PROJECT_VERSION);
}

TEST(ClientStatus, NamesEveryCode) {
  EXPECT_STREQ(winnow_status_name(WINNOW_OK), "WINNOW_OK");
  EXPECT_STREQ(winnow_status_name(WINNOW_ERR_TIMEOUT), "WINNOW_ERR_TIMEOUT");
  EXPECT_STREQ(winnow_status_name(WINNOW_ERR_AUTH), "WINNOW_ERR_AUTH");
  EXPECT_STREQ(winnow_status_name(WINNOW_ERR_SERVER), "WINNOW_ERR_SERVER");
  EXPECT_STREQ(winnow_status_name(13), "WINNOW_ERR_UNKNOWN");
  EXPECT_STREQ(winnow_status_name(-1), "WINNOW_ERR_UNKNOWN");
  winnow_options o;
  winnow_options_init(&o);
  EXPECT_EQ(o.timeout_seconds, 600.0);
  EXPECT_EQ(o.token, nullptr);
  EXPECT_STREQ(o.client_name, "winnow-client");
  EXPECT_EQ(o.capabilities, WINNOW_CAP_IMPLICIT_DRAG | WINNOW_CAP_DEM_SUMMARY);
  EXPECT_EQ(o.part, 0);
  EXPECT_EQ(o.parts, 1);
  EXPECT_EQ(o.max_cells, 16777216);
}
