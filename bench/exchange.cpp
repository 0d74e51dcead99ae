// Link benchmark (issue 5): one exchange of the per-step fields of a
// 1,048,576-cell mesh (the paper's 128 x 128 x 64) through the C client
// library, over loopback TCP and over a Unix socket, beside a plain memory
// copy of the same bytes. The server side is a thread that speaks the
// protocol with the wire/transport layer and answers every FIELDS with a
// fixed RESULTS (no DEM): what is timed is the link alone, including the
// client library's copies. Prints one JSON line.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#include "link/transport.h"
#include "link/wire.h"
#include "winnow/client.h"

namespace {

void check(int rc, const winnow_wire_error& err, const char* what) {
  if (rc != WINNOW_OK) throw std::runtime_error(std::string(what) + ": " + err.text);
}

// The server side: HELLO -> WELCOME, MESH -> RESULTS, then FIELDS -> RESULTS
// until END.
void serve(winnow_listener* l, std::uint64_t cells, bool implicit_drag) {
  winnow_wire_error err{};
  int fd = -1;
  check(winnow_accept(l, 60.0, &fd, &err), err, "accept");
  std::vector<double> eps(cells, 0.6), src(3 * cells, 1.0), beta(cells, 10.0), vp(3 * cells, 0.01);
  std::uint8_t* buf = nullptr;
  std::size_t cap = 0;
  const std::uint64_t max_payload = winnow_wire_fields_size(cells);
  for (;;) {
    winnow_wire_header h{};
    check(winnow_receive_message_into(fd, max_payload, 60.0, &h, &buf, &cap, &err), err, "receive");
    winnow_wire_message m;
    if (h.type == WINNOW_MSG_HELLO) {
      winnow_msg_welcome w{implicit_drag ? WINNOW_CAP_IMPLICIT_DRAG : 0u, "bench", 5};
      winnow_wire_encode_welcome(&w, &m);
    } else if (h.type == WINNOW_MSG_MESH || h.type == WINNOW_MSG_FIELDS) {
      if (h.type == WINNOW_MSG_FIELDS) {
        winnow_msg_fields f{};
        check(winnow_wire_decode_fields(buf, h.length, cells, &f, &err), err, "decode FIELDS");
      }
      winnow_msg_results r{cells, 0.0, implicit_drag, eps.data(), src.data(), beta.data(), vp.data(), 0, nullptr};
      winnow_wire_encode_results(h.step, &r, &m);
    } else {
      winnow_wire_encode_empty(WINNOW_MSG_END, h.step, &m);
      winnow_send_message(fd, &m, 60.0, &err);
      break;
    }
    check(winnow_send_message(fd, &m, 60.0, &err), err, "send");
  }
  std::free(buf);
  winnow_socket_close(fd);
}

struct Timing {
  double ms_per_exchange = 0.0;
  double bytes_per_exchange = 0.0;
};

Timing time_link(const std::string& listen, std::uint64_t n, int exchanges, bool implicit_drag) {
  winnow_listener l{};
  winnow_wire_error err{};
  check(winnow_listen(listen.c_str(), &l, &err), err, "listen");
  std::thread server(serve, &l, n, implicit_drag);
  std::vector<double> centres(3 * n, 0.5), volumes(n, 1e-9), u(3 * n, 0.1), gu(9 * n, 0.0), gp(3 * n, -11.8);
  std::vector<double> eps(n), src(3 * n), beta(n), vp(3 * n);
  winnow_options o;
  winnow_options_init(&o);
  o.capabilities = implicit_drag ? WINNOW_CAP_IMPLICIT_DRAG : 0u;
  o.max_cells = std::int64_t(n);
  winnow_client* c = nullptr;
  int rc = winnow_connect(l.text, &o, &c);
  if (rc == WINNOW_OK) rc = winnow_send_mesh(c, 0, std::int64_t(n), centres.data(), volumes.data(), 1e-4, 0.0, eps.data());
  if (rc == WINNOW_OK) rc = winnow_exchange(c, 1, 1.2, 1.8e-5, 1e-4, u.data(), gu.data(), gp.data(), eps.data(),
                                            src.data(), beta.data(), vp.data());  // warm-up
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < exchanges && rc == WINNOW_OK; ++k)
    rc = winnow_exchange(c, 2 + k, 1.2, 1.8e-5, 1e-4, u.data(), gu.data(), gp.data(), eps.data(), src.data(),
                         beta.data(), vp.data());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (rc != WINNOW_OK) throw std::runtime_error(std::string("exchange: ") + winnow_last_error(c));
  winnow_close(c);
  server.join();
  winnow_listener_close(&l);
  Timing t;
  t.ms_per_exchange = 1e3 * seconds / exchanges;
  t.bytes_per_exchange = double(2 * WINNOW_WIRE_HEADER_SIZE + winnow_wire_fields_size(n) +
                                winnow_wire_results_size(n, implicit_drag));
  return t;
}

// A plain copy of the same bytes (the floor a zero-copy link could reach).
double time_memcpy(std::size_t bytes, int repeats) {
  std::vector<char> a(bytes, 1), b(bytes, 0);
  std::memcpy(b.data(), a.data(), bytes);  // touch both
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < repeats; ++k) {
    a[std::size_t(k) % bytes] = char(k);
    std::memcpy(b.data(), a.data(), bytes);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (b[0] == 42) std::fprintf(stderr, " ");  // keep the copies
  return 1e3 * seconds / repeats;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Winnow link benchmark (prints one JSON line)"};
  std::uint64_t cells = 1048576;
  int exchanges = 10;
  bool no_implicit = false;
  app.add_option("--cells", cells, "Cells of the mesh (default 128 x 128 x 64)")->check(CLI::PositiveNumber);
  app.add_option("--exchanges", exchanges, "Timed exchanges per transport")->check(CLI::PositiveNumber);
  app.add_flag("--no-implicit-drag", no_implicit, "Results without drag coefficient and particle velocity");
  CLI11_PARSE(app, argc, argv);
  const bool implicit = !no_implicit;
  const std::string sock = "/tmp/winnow_bench_exchange_" + std::to_string(getpid()) + ".sock";
  try {
    const Timing tcp = time_link("tcp://127.0.0.1:0", cells, exchanges, implicit);
    const Timing unix_socket = time_link("unix:" + sock, cells, exchanges, implicit);
    const double copy_ms = time_memcpy(std::size_t(tcp.bytes_per_exchange), exchanges);
    std::printf("{\"benchmark\":\"exchange\",\"cells\":%llu,\"implicit_drag\":%s,\"bytes_per_exchange\":%.0f,"
                "\"tcp_ms_per_exchange\":%.4g,\"tcp_bytes_per_second\":%.4g,"
                "\"unix_ms_per_exchange\":%.4g,\"unix_bytes_per_second\":%.4g,"
                "\"memcpy_ms\":%.4g,\"memcpy_bytes_per_second\":%.4g,\"tcp_over_memcpy\":%.3g,"
                "\"unix_over_memcpy\":%.3g,\"exchanges\":%d}\n",
                static_cast<unsigned long long>(cells), implicit ? "true" : "false", tcp.bytes_per_exchange,
                tcp.ms_per_exchange, tcp.bytes_per_exchange / (1e-3 * tcp.ms_per_exchange),
                unix_socket.ms_per_exchange, unix_socket.bytes_per_exchange / (1e-3 * unix_socket.ms_per_exchange),
                copy_ms, tcp.bytes_per_exchange / (1e-3 * copy_ms), tcp.ms_per_exchange / copy_ms,
                unix_socket.ms_per_exchange / copy_ms, exchanges);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "exchange: %s\n", e.what());
    return 1;
  }
  return 0;
}
