// The coupling link end to end (issue 5): `winnow dem serve` and the example
// CFD client (examples/prescribed_flow, built on the C client library) as
// separate processes, over loopback TCP and a Unix socket; a client killed
// mid-run; the server's refusals. Every wait is bounded.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "formats/checkpoint.hpp"
#include "link/transport.h"
#include "link/wire.h"

extern char** environ;

namespace fs = std::filesystem;

namespace {

const std::string kCase = std::string(WINNOW_SOURCE_DIR) + "/examples/prescribed_flow/case.toml";

struct Process {
  pid_t pid = -1;
  fs::path out, err;
};

// Starts argv with stdout and stderr sent to files in `dir`; `env` entries
// ("NAME=value") are added to this process's environment.
Process spawn(const std::vector<std::string>& argv, const fs::path& dir, const std::string& tag,
              const std::vector<std::string>& env = {}) {
  Process p;
  p.out = dir / (tag + ".out");
  p.err = dir / (tag + ".err");
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, 1, p.out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&files, 2, p.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> args, envp;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  for (char** e = environ; *e; ++e) envp.push_back(*e);
  for (const std::string& e : env) envp.push_back(const_cast<char*>(e.c_str()));
  envp.push_back(nullptr);
  EXPECT_EQ(posix_spawn(&p.pid, args[0], &files, nullptr, args.data(), envp.data()), 0) << argv[0];
  posix_spawn_file_actions_destroy(&files);
  return p;
}

// Kills the processes still running when the scope ends (a failed ASSERT
// returns early), so a failing test leaves no server or client behind.
struct KillOnExit {
  std::vector<pid_t> pids;
  ~KillOnExit() {
    for (pid_t p : pids)
      if (p > 0 && waitpid(p, nullptr, WNOHANG) == 0) {
        kill(p, SIGKILL);
        waitpid(p, nullptr, 0);
      }
  }
};

// The raw wait status, or -1 after killing a process that ran past `seconds`.
int wait_for(const Process& p, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  while (waitpid(p.pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(p.pid, SIGKILL);
      waitpid(p.pid, &status, 0);
      ADD_FAILURE() << "process " << p.pid << " ran past " << seconds << " s and was killed";
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return status;
}

std::string read_text(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Waits (bounded) for the server to write the address it listens on.
std::string wait_for_address(const fs::path& file, const Process& server) {
  for (int i = 0; i < 600; ++i) {
    const std::string a = read_text(file);
    if (!a.empty() && a.back() == '\n') return a.substr(0, a.size() - 1);
    int status = 0;
    if (waitpid(server.pid, &status, WNOHANG) != 0) {
      ADD_FAILURE() << "the server exited before listening: " << read_text(server.err);
      return "";
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ADD_FAILURE() << "the server did not write " << file << " within 30 s";
  return "";
}

std::string fmt_time(double t) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", t);
  return text;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("winnow_link_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

Process start_server(const fs::path& dir, const std::string& listen, const std::vector<std::string>& env = {}) {
  return spawn({WINNOW_BINARY, "dem", "serve", kCase, "--listen", listen, "--address-file", (dir / "address").string(),
                "-o", (dir / "out").string()},
               dir, "server", env);
}

// The last "solid volume in the cells" the example printed.
double last_solid_volume(const std::string& out) {
  const std::string key = "solid volume in the cells ";
  const auto at = out.rfind(key);
  return at == std::string::npos ? NAN : std::stod(out.substr(at + key.size()));
}

// 100 coupled steps; the cells hold the 512 beads' whole volume (the case's
// conservative mode) at every report; both sides exit 0; the server's
// checkpoint is at the client's last time.
void run_hundred_steps(const std::string& name, const std::string& listen) {
  const fs::path dir = fresh_dir(name);
  const Process server = start_server(dir, listen);
  const std::string address = wait_for_address(dir / "address", server);
  ASSERT_FALSE(address.empty());
  const Process client = spawn({WINNOW_EXAMPLE_CLIENT, address, "--steps", "100"}, dir, "client");
  const int client_status = wait_for(client, 120.0);
  const int server_status = wait_for(server, 30.0);
  const std::string out = read_text(client.out);
  ASSERT_TRUE(WIFEXITED(client_status) && WEXITSTATUS(client_status) == 0) << read_text(client.err);
  ASSERT_TRUE(WIFEXITED(server_status) && WEXITSTATUS(server_status) == 0) << read_text(server.err);
  EXPECT_NE(out.find("step  100  t = 0.0200 s  512 particles  KE "), std::string::npos) << out;
  const double beads = 512 * M_PI / 6.0 * 8e-9;
  EXPECT_NEAR(last_solid_volume(out) / beads, 1.0, 1e-9) << out;
  const winnow::DemState state = winnow::read_checkpoint((dir / "out" / "checkpoint.wnc").string());
  EXPECT_NEAR(state.time, 100 * 2e-4, 1e-12);
  EXPECT_NE(read_text(server.out).find("done: 1200 DEM steps, 100 CFD steps"), std::string::npos)
      << read_text(server.out);
  fs::remove_all(dir);
}

// The number after `key` in the last report line of an example's output.
double last_reported(const std::string& out, const std::string& key) {
  const auto at = out.rfind(key);
  return at == std::string::npos ? NAN : std::stod(out.substr(at + key.size()));
}

// One example client, `steps` steps against a fresh server; its output.
std::string run_example(const std::string& client_binary, const std::string& name, int steps) {
  const fs::path dir = fresh_dir(name);
  const Process server = start_server(dir, "tcp://127.0.0.1:0");
  const std::string address = wait_for_address(dir / "address", server);
  if (address.empty()) return "";
  const Process client = spawn({client_binary, address, "--steps", std::to_string(steps)}, dir, "client");
  const int client_status = wait_for(client, 120.0);
  const int server_status = wait_for(server, 30.0);
  const std::string out = read_text(client.out);
  EXPECT_TRUE(WIFEXITED(client_status) && WEXITSTATUS(client_status) == 0) << read_text(client.err);
  EXPECT_TRUE(WIFEXITED(server_status) && WEXITSTATUS(server_status) == 0) << read_text(server.err);
  fs::remove_all(dir);
  return out;
}

}  // namespace

// The Fortran example (include/winnow/winnow.f90's module, the struct call
// winnow_exchange_fields, the shared library) against the C example (the
// positional call, the static library) on the same case: the DEM is
// deterministic, so the same fields in give the same results out. Both print
// seven significant digits: equal to a relative 1e-6 (twice the printing's
// half-unit), and the solid volume is the beads' own (the conservative cell
// mode) to the 1e-9 of its ten digits. A wrong stride, a swapped array or a
// struct laid out differently from C's would change the force.
TEST(Link, FortranClientGetsWhatTheCClientGets) {
#ifndef WINNOW_FORTRAN_EXAMPLE_CLIENT
  GTEST_SKIP() << "built with -DWINNOW_FORTRAN=OFF: no Fortran example";
#else
  const std::string c_out = run_example(WINNOW_EXAMPLE_CLIENT, "c_example", 20);
  const std::string f_out = run_example(WINNOW_FORTRAN_EXAMPLE_CLIENT, "fortran_example", 20);
  ASSERT_NE(f_out.find("step   20  t = 0.0040 s  512 particles  KE "), std::string::npos) << f_out;
  const double beads = 512 * M_PI / 6.0 * 8e-9;
  EXPECT_NEAR(last_reported(f_out, "solid volume in the cells ") / beads, 1.0, 1e-9) << f_out;
  const double c_force = last_reported(c_out, "gas force on the bed ");
  const double f_force = last_reported(f_out, "gas force on the bed ");
  ASSERT_GT(c_force, 0.0) << c_out;
  EXPECT_NEAR(f_force / c_force, 1.0, 1e-6) << "C:\n" << c_out << "\nFortran:\n" << f_out;
  // KE is printed to four digits: twice the half-unit is 1e-3.
  EXPECT_NEAR(last_reported(f_out, "KE ") / last_reported(c_out, "KE "), 1.0, 1e-3);
#endif
}

TEST(Link, HundredCoupledStepsOverTcp) { run_hundred_steps("tcp", "tcp://127.0.0.1:0"); }

TEST(Link, HundredCoupledStepsOverAUnixSocket) {
  const fs::path sock = fs::temp_directory_path() / ("winnow_link_" + std::to_string(getpid()) + ".sock");
  run_hundred_steps("unix", "unix:" + sock.string());
  EXPECT_FALSE(fs::exists(sock)) << "the server leaves no socket file behind";
}

// A CFD code that asks for output (OUTPUT) whenever it writes a time, at
// the server's own frame times (steps 50 and 100 of a 0.01 s interval at
// 2e-4 s) and then ends: each state is written once, so the particles'
// series holds steps 0, 50 and 100, not 50 and 100 twice and 100 a third
// time at the end.
TEST(Link, OutputRequestedAtAFrameTimeWritesTheStateOnce) {
  const fs::path dir = fresh_dir("output");
  KillOnExit guard;
  const Process server = start_server(dir, "tcp://127.0.0.1:0");
  guard.pids.push_back(server.pid);
  const std::string address = wait_for_address(dir / "address", server);
  ASSERT_FALSE(address.empty());
  const Process client = spawn({WINNOW_EXAMPLE_CLIENT, address, "--steps", "100", "--output-every", "50"}, dir, "client");
  guard.pids.push_back(client.pid);
  const int client_status = wait_for(client, 120.0);
  const int server_status = wait_for(server, 30.0);
  ASSERT_TRUE(WIFEXITED(client_status) && WEXITSTATUS(client_status) == 0) << read_text(client.err);
  ASSERT_TRUE(WIFEXITED(server_status) && WEXITSTATUS(server_status) == 0) << read_text(server.err);
  EXPECT_NE(read_text(server.out).find("done: 1200 DEM steps, 100 CFD steps, 3 frames"), std::string::npos)
      << read_text(server.out);
  const std::string series = read_text(dir / "out" / "particles.pvd");
  std::vector<double> times;
  for (std::size_t at = series.find("timestep=\""); at != std::string::npos; at = series.find("timestep=\"", at + 1))
    times.push_back(std::stod(series.substr(at + 10)));
  ASSERT_EQ(times.size(), 3u) << series;
  EXPECT_NEAR(times[0], 0.0, 1e-12);
  EXPECT_NEAR(times[1], 0.01, 1e-9);
  EXPECT_NEAR(times[2], 0.02, 1e-9);
  fs::remove_all(dir);
}

// The client dies (SIGKILL) before sending step 6: the server says it was
// waiting for FIELDS of step 6, writes a readable checkpoint at the end of
// step 5, and exits non-zero.
TEST(Link, ClientKilledMidRunLeavesACheckpoint) {
  const fs::path dir = fresh_dir("kill");
  const Process server = start_server(dir, "tcp://127.0.0.1:0");
  const std::string address = wait_for_address(dir / "address", server);
  ASSERT_FALSE(address.empty());
  const Process client = spawn({WINNOW_EXAMPLE_CLIENT, address, "--steps", "100", "--kill-at-step", "6"}, dir, "client");
  const int client_status = wait_for(client, 60.0);
  const int server_status = wait_for(server, 60.0);
  EXPECT_TRUE(WIFSIGNALED(client_status) && WTERMSIG(client_status) == SIGKILL);
  ASSERT_TRUE(WIFEXITED(server_status)) << server_status;
  EXPECT_EQ(WEXITSTATUS(server_status), 3);
  const std::string err = read_text(server.err);
  EXPECT_NE(err.find("waiting for FIELDS of step 6 from client 'prescribed_flow example' (part 0 of 1)"),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("closed"), std::string::npos) << err;
  const winnow::DemState state = winnow::read_checkpoint((dir / "out" / "checkpoint.wnc").string());
  EXPECT_NEAR(state.time, 5 * 2e-4, 1e-12);
  EXPECT_EQ(state.particles.size(), 512u);
  fs::remove_all(dir);
}

namespace {

// The example's case with an outlet that takes the lattice's top layer (64
// beads, centres at 16.5 mm give or take the 0.1 mm jitter) in the first
// DEM step.
fs::path case_with_top_outlet(const fs::path& dir) {
  const fs::path file = dir / "case.toml";
  std::ofstream(file) << read_text(kCase)
                      << "\n[[outlet]]\nname = \"top\"\ntype = \"plane\"\npoint = [0.0, 0.0, 0.0155]\n"
                         "normal = [0.0, 0.0, 1.0]\n";
  return file;
}

// `steps` coupled steps from `start_time`, the server restarted from
// `restart` when it is not empty; both sides must exit 0. Returns what the
// client printed.
std::string run_steps(const fs::path& dir, const fs::path& case_file, const fs::path& out, int steps,
                      double start_time, const fs::path& restart = {}) {
  std::vector<std::string> argv{WINNOW_BINARY, "dem", "serve", case_file.string(), "--address-file",
                                (dir / "address").string(), "-o", out.string()};
  if (!restart.empty()) argv.insert(argv.end(), {"--restart", restart.string()});
  fs::remove(dir / "address");
  const Process server = spawn(argv, dir, "server");
  const std::string address = wait_for_address(dir / "address", server);
  if (address.empty()) return "";
  const Process client = spawn({WINNOW_EXAMPLE_CLIENT, address, "--steps", std::to_string(steps), "--start-time",
                                fmt_time(start_time)},
                               dir, "client");
  const int client_status = wait_for(client, 120.0);
  const int server_status = wait_for(server, 30.0);
  EXPECT_TRUE(WIFEXITED(client_status) && WEXITSTATUS(client_status) == 0) << read_text(client.err);
  EXPECT_TRUE(WIFEXITED(server_status) && WEXITSTATUS(server_status) == 0) << read_text(server.err);
  return read_text(client.out);
}

// The "gas force on the bed ..." the client printed for `step`.
std::string gas_force_at(const std::string& out, int step) {
  char head[32];
  std::snprintf(head, sizeof head, "step %4d ", step);
  const auto line = out.find(head);
  if (line == std::string::npos) return "step " + std::to_string(step) + " not printed";
  const auto at = out.find("gas force on the bed", line);
  return out.substr(at, out.find(" N ", at) - at);
}

std::vector<std::vector<double>> csv_rows(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

// A coupled run stopped at step 10 and restarted from the server's
// checkpoint (whose DEM step is the CFD step over the sub-steps, not the
// case's own) ends at step 20 in the same state, bit for bit, as a run that
// went straight through, and returns the same sources at step 20 (to the
// digits the client prints). The server's
// outlets.csv counts the 64 beads the outlet takes, once: a row at the end
// of each part (the frame interval, 0.01 s, is longer than the run).
TEST(Link, RestartedServerContinuesTheRunBitIdentical) {
  const fs::path dir = fresh_dir("restart");
  const fs::path case_file = case_with_top_outlet(dir);
  const std::string straight = run_steps(dir, case_file, dir / "straight", 20, 0.0);
  run_steps(dir, case_file, dir / "parts", 10, 0.0);
  const std::string resumed = run_steps(dir, case_file, dir / "parts", 10, 10 * 2e-4, dir / "parts" / "checkpoint.wnc");
  EXPECT_EQ(gas_force_at(resumed, 10), gas_force_at(straight, 20));
  EXPECT_NE(gas_force_at(straight, 20), "gas force on the bed 0.000000e+00");
  const winnow::DemState a = winnow::read_checkpoint((dir / "straight" / "checkpoint.wnc").string());
  const winnow::DemState b = winnow::read_checkpoint((dir / "parts" / "checkpoint.wnc").string());
  EXPECT_EQ(a.steps, 240);
  EXPECT_EQ(b.steps, a.steps);
  EXPECT_EQ(b.time, a.time);
  ASSERT_EQ(a.particles.size(), 512u - 64u);
  ASSERT_EQ(b.particles.size(), a.particles.size());
  EXPECT_EQ(a.particles.id, b.particles.id);
  EXPECT_EQ(std::memcmp(a.particles.pos.data(), b.particles.pos.data(), a.particles.size() * sizeof(winnow::Vec3)), 0);
  EXPECT_EQ(std::memcmp(a.particles.vel.data(), b.particles.vel.data(), a.particles.size() * sizeof(winnow::Vec3)), 0);
  EXPECT_EQ(std::memcmp(a.particles.omega.data(), b.particles.omega.data(), a.particles.size() * sizeof(winnow::Vec3)),
            0);
  EXPECT_EQ(b.outlet_count, std::vector<long>{64});
  const double bead_mass = 2500.0 * M_PI / 6.0 * 8e-9;
  // time, count, mass, total count, total mass: the first part's last row,
  // then the second's, which took nothing more.
  const auto rows = csv_rows(dir / "parts" / "outlets.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_NEAR(rows[0][0], 0.002, 1e-12);
  EXPECT_EQ(rows[0][1], 64.0);
  EXPECT_NEAR(rows[0][2], 64 * bead_mass, 1e-9 * 64 * bead_mass);
  EXPECT_NEAR(rows[1][0], 0.004, 1e-12);
  EXPECT_EQ(rows[1][1], 0.0);
  EXPECT_EQ(rows[1][3], 64.0);
  EXPECT_EQ(csv_rows(dir / "straight" / "outlets.csv").back()[3], 64.0);
  fs::remove_all(dir);
}

namespace {

// OMP_WAIT_POLICY as the server process sees it ("" if unset), read from
// /proc once it listens; the server is then killed.
std::string server_wait_policy(const std::string& name, const std::vector<std::string>& env) {
  const fs::path dir = fresh_dir(name);
  const Process server = start_server(dir, "tcp://127.0.0.1:0", env);
  const KillOnExit guard{{server.pid}};
  if (wait_for_address(dir / "address", server).empty()) return "server did not start";
  std::stringstream entries(read_text("/proc/" + std::to_string(server.pid) + "/environ"));
  std::string policy;
  for (std::string entry; std::getline(entries, entry, '\0');)
    if (entry.rfind("OMP_WAIT_POLICY=", 0) == 0) policy = entry.substr(16);
  fs::remove_all(dir);
  return policy;
}

}  // namespace

// The coupled processes' OpenMP threads sleep while they wait
// (OMP_WAIT_POLICY=passive, apps/winnow.cpp says why) unless the user set
// the policy, which is then kept.
TEST(Link, ServerThreadsWaitPassivelyUnlessTheUserChose) {
  const char* outer = std::getenv("OMP_WAIT_POLICY");
  const std::string saved = outer ? outer : "";
  unsetenv("OMP_WAIT_POLICY");
  EXPECT_EQ(server_wait_policy("policy_unset", {}), "passive");
  EXPECT_EQ(server_wait_policy("policy_active", {"OMP_WAIT_POLICY=active"}), "active");
  if (outer) setenv("OMP_WAIT_POLICY", saved.c_str(), 1);
}

// A token: a client without it is refused (WINNOW_ERR_AUTH, in words) and
// the server goes on listening, so the client with it then couples. Listening
// beyond loopback without a token is refused before anything is bound.
TEST(Link, TokenIsRequiredWhenSetAndBeyondLoopback) {
  const fs::path dir = fresh_dir("token");
  {
    KillOnExit guard;
    const Process server = start_server(dir, "tcp://127.0.0.1:0", {"WINNOW_TOKEN=s3cret"});
    guard.pids.push_back(server.pid);
    const std::string address = wait_for_address(dir / "address", server);
    ASSERT_FALSE(address.empty());
    const Process client = spawn({WINNOW_EXAMPLE_CLIENT, address, "--steps", "3"}, dir, "client");
    const int client_status = wait_for(client, 60.0);
    EXPECT_TRUE(WIFEXITED(client_status) && WEXITSTATUS(client_status) == 1);
    EXPECT_NE(read_text(client.err).find("WINNOW_ERR_AUTH"), std::string::npos) << read_text(client.err);
    EXPECT_NE(read_text(client.err).find("no token"), std::string::npos) << read_text(client.err);
    const Process client2 = spawn({WINNOW_EXAMPLE_CLIENT, address, "--steps", "3"}, dir, "client2",
                                  {"WINNOW_TOKEN=s3cret"});
    const int client2_status = wait_for(client2, 60.0);
    const int server_status = wait_for(server, 60.0);
    EXPECT_TRUE(WIFEXITED(client2_status) && WEXITSTATUS(client2_status) == 0) << read_text(client2.err);
    EXPECT_TRUE(WIFEXITED(server_status) && WEXITSTATUS(server_status) == 0) << read_text(server.err);
    EXPECT_NE(read_text(server.out).find("refused a connection (WINNOW_ERR_AUTH)"), std::string::npos)
        << read_text(server.out);
  }
  {
    const Process server = start_server(dir, "tcp://0.0.0.0:0");
    const int status = wait_for(server, 30.0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1);
    EXPECT_NE(read_text(server.err).find("WINNOW_TOKEN"), std::string::npos) << read_text(server.err);
  }
  fs::remove_all(dir);
}

namespace {

// Sends `bytes` as one raw message on `fd`.
void send_raw(int fd, const std::vector<std::uint8_t>& bytes) {
  winnow_wire_message raw{};  // segment 0 is always the message's own prefix
  ASSERT_LE(bytes.size(), sizeof raw.prefix);
  std::copy(bytes.begin(), bytes.end(), raw.prefix);
  raw.segment[0] = {raw.prefix, bytes.size()};
  raw.segments = 1;
  raw.total = bytes.size();
  winnow_wire_error err{};
  ASSERT_EQ(winnow_send_message(fd, &raw, 10.0, &err), WINNOW_OK) << err.text;
}

// A HELLO from `name`, as bytes.
std::vector<std::uint8_t> hello_bytes(const std::string& name) {
  winnow_msg_hello hello{};
  hello.parts = 1;
  hello.name = name.c_str();
  hello.name_length = std::uint32_t(name.size());
  winnow_wire_message m;
  EXPECT_EQ(winnow_wire_encode_hello(&hello, &m), WINNOW_OK);
  std::vector<std::uint8_t> bytes;
  for (int s = 0; s < m.segments; ++s)
    bytes.insert(bytes.end(), static_cast<const std::uint8_t*>(m.segment[s].data),
                 static_cast<const std::uint8_t*>(m.segment[s].data) + m.segment[s].size);
  return bytes;
}

// Connects to `address`, sends `bytes` (none: a port scan's connect and
// close) and returns the code and text of the ERROR that comes back (code
// 0 when nothing is expected).
std::pair<unsigned, std::string> stray_connection(const std::string& address, const std::vector<std::uint8_t>& bytes) {
  int fd = -1;
  winnow_wire_error err{};
  EXPECT_EQ(winnow_dial(address.c_str(), 10.0, &fd, &err), WINNOW_OK) << err.text;
  if (fd < 0 || bytes.empty()) {
    if (fd >= 0) winnow_socket_close(fd);
    return {0, ""};
  }
  send_raw(fd, bytes);
  winnow_wire_header h{};
  std::uint8_t* payload = nullptr;
  std::pair<unsigned, std::string> out{0, "no ERROR came back"};
  if (winnow_receive_message(fd, 1 << 20, 30.0, &h, &payload, &err) == WINNOW_OK && h.type == WINNOW_MSG_ERROR) {
    winnow_msg_error e{};
    if (winnow_wire_decode_error(payload, h.length, &e, &err) == WINNOW_OK) out = {e.code, std::string(e.text, e.text_length)};
  }
  std::free(payload);
  winnow_socket_close(fd);
  return out;
}

}  // namespace

// Whatever connects before the real client — a port scan, a client speaking
// protocol version 2, garbage, a HELLO announcing a 1.9 GB payload, a
// client whose name carries a terminal escape sequence and a wrong part
// count — gets an ERROR back in words (or nothing, if it said nothing), is
// logged and dropped; the server goes on listening, and the real client
// then couples as if nothing had happened. Nothing of a refused name's
// control bytes reaches the log.
TEST(Link, StrayConnectionsDoNotStopTheServer) {
  const fs::path dir = fresh_dir("stray");
  KillOnExit guard;
  const Process server = start_server(dir, "tcp://127.0.0.1:0");
  guard.pids.push_back(server.pid);
  const std::string address = wait_for_address(dir / "address", server);
  ASSERT_FALSE(address.empty());

  EXPECT_EQ(stray_connection(address, {}).first, 0u);  // a port scan
  std::vector<std::uint8_t> version2 = hello_bytes("test");
  version2[4] = 2;  // version 2, little-endian u16 at offset 4
  auto reply = stray_connection(address, version2);
  EXPECT_EQ(reply.first, unsigned(WINNOW_ERR_VERSION)) << reply.second;
  EXPECT_NE(reply.second.find("version"), std::string::npos) << reply.second;
  std::vector<std::uint8_t> garbage = hello_bytes("test");
  for (std::size_t i = 0; i < 8; ++i) garbage[i] = std::uint8_t(0xA5 ^ i);
  reply = stray_connection(address, garbage);
  EXPECT_EQ(reply.first, unsigned(WINNOW_ERR_PROTOCOL)) << reply.second;
  EXPECT_NE(reply.second.find("magic"), std::string::npos) << reply.second;
  // The header alone, announcing 1.9 GB: refused on its length, before any
  // payload is read or allocated.
  std::vector<std::uint8_t> huge = hello_bytes("test");
  huge.resize(WINNOW_WIRE_HEADER_SIZE);
  const std::uint64_t length = 1900000000ull;
  std::memcpy(huge.data() + 16, &length, sizeof length);  // u64 payload length at offset 16
  reply = stray_connection(address, huge);
  EXPECT_EQ(reply.first, unsigned(WINNOW_ERR_TOO_LARGE)) << reply.second;
  EXPECT_NE(reply.second.find("1900000000"), std::string::npos) << reply.second;
  std::vector<std::uint8_t> escape = hello_bytes("evil\x1b[31mred\nforged log line");
  std::memcpy(escape.data() + WINNOW_WIRE_HEADER_SIZE + 8, "\x07\x00\x00\x00", 4);  // parts = 7, part 0: fine
  std::memcpy(escape.data() + WINNOW_WIRE_HEADER_SIZE + 4, "\x09\x00\x00\x00", 4);  // part 9 >= parts: refused
  reply = stray_connection(address, escape);
  EXPECT_EQ(reply.first, unsigned(WINNOW_ERR_DATA)) << reply.second;

  const Process client = spawn({WINNOW_EXAMPLE_CLIENT, address, "--steps", "5"}, dir, "client");
  const int client_status = wait_for(client, 60.0);
  const int server_status = wait_for(server, 60.0);
  EXPECT_TRUE(WIFEXITED(client_status) && WEXITSTATUS(client_status) == 0) << read_text(client.err);
  EXPECT_TRUE(WIFEXITED(server_status) && WEXITSTATUS(server_status) == 0) << read_text(server.err);
  const std::string log = read_text(server.out) + read_text(server.err);
  std::size_t refused = 0;
  for (std::size_t at = log.find("refused a connection"); at != std::string::npos;
       at = log.find("refused a connection", at + 1))
    ++refused;
  EXPECT_EQ(refused, 5u) << log;  // the port scan's empty connection included
  EXPECT_EQ(log.find('\x1b'), std::string::npos) << "an escape sequence reached the log";
  EXPECT_EQ(log.find("\nforged log line"), std::string::npos) << log;
  EXPECT_NE(log.find("evil?[31mred?forged log line"), std::string::npos) << log;
  EXPECT_NE(log.find("done: 60 DEM steps, 5 CFD steps"), std::string::npos) << log;
  fs::remove_all(dir);
}

// A server restarted from a coupled run's checkpoint whose client never
// comes stops when [link] timeout has passed, and leaves the checkpoint as
// it was: nothing ran, and a checkpoint written then would lack the fluid
// forces that make the restart bit for bit.
TEST(Link, ServerThatServedNothingLeavesTheCheckpointAlone) {
  const fs::path dir = fresh_dir("no_client");
  const fs::path case_file = dir / "case.toml";
  std::string text = read_text(kCase);
  const auto at = text.find("timeout = 120.0");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 15, "timeout = 3.0");
  std::ofstream(case_file) << text;
  run_steps(dir, case_file, dir / "run", 5, 0.0);
  const fs::path checkpoint = dir / "run" / "checkpoint.wnc";
  const std::string before = read_text(checkpoint);
  ASSERT_TRUE(winnow::read_checkpoint(checkpoint.string()).fluid.present);
  fs::remove(dir / "address");
  const Process server = spawn({WINNOW_BINARY, "dem", "serve", case_file.string(), "--address-file",
                                (dir / "address").string(), "-o", (dir / "run").string(), "--restart",
                                checkpoint.string()},
                               dir, "server_alone");
  ASSERT_FALSE(wait_for_address(dir / "address", server).empty());
  EXPECT_FALSE(stray_connection(read_text(dir / "address").substr(0, read_text(dir / "address").size() - 1), {}).first);
  const int status = wait_for(server, 30.0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 3) << read_text(server.err);
  EXPECT_NE(read_text(server.err).find("no checkpoint written"), std::string::npos) << read_text(server.err);
  EXPECT_TRUE(read_text(checkpoint) == before) << "the checkpoint was rewritten";
  fs::remove_all(dir);
}

// A mesh that covers a quarter of the box along each axis leaves most of
// the beads outside it; each would count in its nearest cell, piling more
// solid into the boundary cells than they can hold. The server refuses to
// send such a void fraction: an ERROR naming the cell and the cause, to the
// client and in its own log, and it stops.
TEST(Link, MeshThatDoesNotCoverTheParticlesIsRefused) {
  const fs::path dir = fresh_dir("small_mesh");
  KillOnExit guard;
  const Process server = start_server(dir, "tcp://127.0.0.1:0");
  guard.pids.push_back(server.pid);
  const std::string address = wait_for_address(dir / "address", server);
  ASSERT_FALSE(address.empty());
  const Process client = spawn({WINNOW_EXAMPLE_CLIENT, address, "--steps", "3", "--mesh-scale", "0.25"}, dir, "client");
  const int client_status = wait_for(client, 60.0);
  const int server_status = wait_for(server, 60.0);
  EXPECT_TRUE(WIFEXITED(client_status) && WEXITSTATUS(client_status) == 1) << read_text(client.err);
  EXPECT_NE(read_text(client.err).find("WINNOW_ERR_DATA"), std::string::npos) << read_text(client.err);
  EXPECT_NE(read_text(client.err).find("outside the CFD mesh"), std::string::npos) << read_text(client.err);
  EXPECT_TRUE(WIFEXITED(server_status) && WEXITSTATUS(server_status) == 3) << read_text(server.err);
  EXPECT_NE(read_text(server.err).find("holds more solid than its volume"), std::string::npos) << read_text(server.err);
  fs::remove_all(dir);
}

// Gas at 1e9 m/s blows the bed apart within a step: the server tells the
// client why (WINNOW_ERR_SERVER, with the DEM's own message and the likely
// cause, the gas) instead of
// closing the connection without a word, and writes no checkpoint of a
// state gone non-finite.
TEST(Link, UnstableDemIsReportedToTheClient) {
  const fs::path dir = fresh_dir("unstable");
  KillOnExit guard;
  const Process server = start_server(dir, "tcp://127.0.0.1:0");
  guard.pids.push_back(server.pid);
  const std::string address = wait_for_address(dir / "address", server);
  ASSERT_FALSE(address.empty());
  const Process client = spawn({WINNOW_EXAMPLE_CLIENT, address, "--steps", "3", "--velocity", "1e9"}, dir, "client");
  const int client_status = wait_for(client, 60.0);
  const int server_status = wait_for(server, 60.0);
  EXPECT_TRUE(WIFEXITED(client_status) && WEXITSTATUS(client_status) == 1) << read_text(client.err);
  EXPECT_NE(read_text(client.err).find("WINNOW_ERR_SERVER"), std::string::npos) << read_text(client.err);
  // The likely cause, not "reduce the time step" (formats/instability_advice.hpp).
  EXPECT_NE(read_text(client.err).find("the gas velocity the CFD side sent: up to 1e+09 m/s"), std::string::npos)
      << read_text(client.err);
  EXPECT_TRUE(WIFEXITED(server_status) && WEXITSTATUS(server_status) != 0) << read_text(server.err);
  EXPECT_FALSE(fs::exists(dir / "out" / "checkpoint.wnc")) << read_text(server.err);
  fs::remove_all(dir);
}

// The server dies (SIGKILL) mid-run: the client library says which message
// of which step it was waiting for, and the example exits non-zero.
TEST(Link, ServerKilledMidRunIsReportedByTheClient) {
  const fs::path dir = fresh_dir("server_kill");
  const Process server = start_server(dir, "tcp://127.0.0.1:0");
  const std::string address = wait_for_address(dir / "address", server);
  ASSERT_FALSE(address.empty());
  // Bounded (a few seconds' worth, far more than the 20 steps it waits
  // for), so that a client orphaned by a killed test run ends by itself.
  const Process client = spawn({WINNOW_EXAMPLE_CLIENT, address, "--steps", "20000"}, dir, "client");
  const KillOnExit guard{{server.pid, client.pid}};
  for (int i = 0; i < 600 && read_text(client.out).find("step   20") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_NE(read_text(client.out).find("step   20"), std::string::npos) << read_text(client.err);
  kill(server.pid, SIGKILL);
  const int server_status = wait_for(server, 30.0);
  const int client_status = wait_for(client, 60.0);
  EXPECT_TRUE(WIFSIGNALED(server_status));
  EXPECT_TRUE(WIFEXITED(client_status) && WEXITSTATUS(client_status) == 1);
  const std::string err = read_text(client.err);
  EXPECT_NE(err.find("WINNOW_ERR_CLOSED"), std::string::npos) << err;
  // Waiting for RESULTS, or (if the server died before the fields went out)
  // sending FIELDS: either way the step is named.
  EXPECT_TRUE(err.find("RESULTS of step") != std::string::npos || err.find("FIELDS of step") != std::string::npos)
      << err;
  fs::remove_all(dir);
}

// The server stops at its end time (here 10 CFD steps): it answers the next
// FIELDS with END, exits 0 with its final checkpoint, and the client is told
// the server ended the run.
TEST(Link, ServerEndsTheRunAtItsEndTime) {
  const fs::path dir = fresh_dir("end_time");
  const Process server = spawn({WINNOW_BINARY, "dem", "serve", kCase, "--end-time", "0.002", "--address-file",
                                (dir / "address").string(), "-o", (dir / "out").string()},
                               dir, "server");
  const std::string address = wait_for_address(dir / "address", server);
  ASSERT_FALSE(address.empty());
  const Process client = spawn({WINNOW_EXAMPLE_CLIENT, address, "--steps", "100"}, dir, "client");
  const int client_status = wait_for(client, 60.0);
  const int server_status = wait_for(server, 60.0);
  EXPECT_TRUE(WIFEXITED(server_status) && WEXITSTATUS(server_status) == 0) << read_text(server.err);
  EXPECT_NE(read_text(client.err).find("ended the run"), std::string::npos) << read_text(client.err);
  EXPECT_TRUE(WIFEXITED(client_status));
  EXPECT_NEAR(winnow::read_checkpoint((dir / "out" / "checkpoint.wnc").string()).time, 0.002, 1e-12);
  fs::remove_all(dir);
}

namespace {

// Five coupled steps of the example's flow through the C library with the
// mesh split over `parts` connections (cells in order, split at
// part * N / parts), each part in its own thread; returns the results of
// the last step, joined in part order.
struct Joined {
  std::vector<double> void_fraction, source, drag_coefficient, particle_velocity;
};

Joined couple_in_parts(int parts, const std::string& name) {
  const fs::path dir = fresh_dir(name);
  const Process server = start_server(dir, "tcp://127.0.0.1:0");
  const std::string address = wait_for_address(dir / "address", server);
  const int nx = 4, ny = 4, nz = 12, n = nx * ny * nz;
  std::vector<double> centres, volumes;
  const double h[3] = {0.0176 / nx, 0.0176 / ny, 0.06 / nz};
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        centres.insert(centres.end(), {(i + 0.5) * h[0], (j + 0.5) * h[1], (k + 0.5) * h[2]});
        volumes.push_back(h[0] * h[1] * h[2]);
      }
  Joined out;
  out.void_fraction.resize(n);
  out.source.resize(3 * n);
  out.drag_coefficient.resize(n);
  out.particle_velocity.resize(3 * n);
  std::vector<std::string> errors(static_cast<std::size_t>(parts));
  std::vector<std::thread> threads;
  for (int part = 0; part < parts; ++part)
    threads.emplace_back([&, part] {
      const int lo = part * n / parts, hi = (part + 1) * n / parts, m = hi - lo;
      winnow_options o;
      winnow_options_init(&o);
      o.part = part;
      o.parts = parts;
      o.timeout_seconds = 60.0;
      winnow_client* c = nullptr;
      std::vector<double> u(3 * std::size_t(m)), gu(9 * std::size_t(m), 0.0), gp(3 * std::size_t(m));
      for (int k = 0; k < m; ++k) {
        u[3 * k + 2] = 0.5 + 0.001 * (lo + k);  // differs per cell, so a mix-up shows
        gp[3 * k + 2] = -1.2 * 9.81;
      }
      int rc = winnow_connect(address.c_str(), &o, &c);
      if (rc == WINNOW_OK)
        rc = winnow_send_mesh(c, 0, m, &centres[3 * std::size_t(lo)], &volumes[std::size_t(lo)], 2e-4, 0.0,
                              &out.void_fraction[std::size_t(lo)]);
      for (int step = 1; step <= 5 && rc == WINNOW_OK; ++step)
        rc = winnow_exchange(c, step, 1.2, 1.8e-5, 2e-4, u.data(), gu.data(), gp.data(),
                             &out.void_fraction[std::size_t(lo)], &out.source[3 * std::size_t(lo)],
                             &out.drag_coefficient[std::size_t(lo)], &out.particle_velocity[3 * std::size_t(lo)]);
      if (rc != WINNOW_OK) errors[std::size_t(part)] = winnow_last_error(c);
      winnow_close(c);
    });
  for (std::thread& t : threads) t.join();
  const int status = wait_for(server, 60.0);
  for (const std::string& e : errors) EXPECT_EQ(e, "");
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << read_text(server.err);
  EXPECT_NE(read_text(server.out).find("from " + std::to_string(parts) + " connection(s)"), std::string::npos);
  fs::remove_all(dir);
  return out;
}

}  // namespace

// The "direct" arrangement (docs/protocol.md, "Several connections, one
// mesh"): the same mesh and fields split over 3 connections give the same
// results, bit for bit, as over one.
TEST(Link, SplitMeshGivesTheSameResultsAsOneConnection) {
  const Joined one = couple_in_parts(1, "parts1");
  const Joined three = couple_in_parts(3, "parts3");
  EXPECT_EQ(one.void_fraction, three.void_fraction);
  EXPECT_EQ(one.source, three.source);
  EXPECT_EQ(one.drag_coefficient, three.drag_coefficient);
  EXPECT_EQ(one.particle_velocity, three.particle_velocity);
  double solid = 0.0;
  for (double e : one.void_fraction) solid += 1.0 - e;
  EXPECT_GT(solid, 0.0);
}

// docs/protocol.md, MESH: every MESH's start time must be the DEM's clock
// (within dt_F / 2), a fresh server's included: it is at t = 0, and a
// client that starts at 0.5 s is refused (ERROR code 8 naming both clocks)
// instead of coupling two clocks that disagree. Nothing was served, so no
// checkpoint is written.
TEST(Link, FreshServerRefusesAClientClockThatIsNotZero) {
  const fs::path dir = fresh_dir("fresh_clock");
  KillOnExit guard;
  const Process server = start_server(dir, "tcp://127.0.0.1:0");
  guard.pids.push_back(server.pid);
  const std::string address = wait_for_address(dir / "address", server);
  ASSERT_FALSE(address.empty());
  const Process client = spawn({WINNOW_EXAMPLE_CLIENT, address, "--steps", "3", "--start-time", "0.5"}, dir, "client");
  guard.pids.push_back(client.pid);
  const int client_status = wait_for(client, 60.0);
  const int server_status = wait_for(server, 60.0);
  EXPECT_TRUE(WIFEXITED(client_status) && WEXITSTATUS(client_status) == 1) << read_text(client.err);
  EXPECT_NE(read_text(client.err).find("WINNOW_ERR_DATA"), std::string::npos) << read_text(client.err);
  EXPECT_NE(read_text(client.err).find("the CFD clock is at 0.5 s but the DEM is at 0 s"), std::string::npos)
      << read_text(client.err);
  EXPECT_TRUE(WIFEXITED(server_status) && WEXITSTATUS(server_status) == 3) << read_text(server.err);
  EXPECT_FALSE(fs::exists(dir / "out" / "checkpoint.wnc"));
  fs::remove_all(dir);
}

// docs/protocol.md, Framing: once the client is welcomed, a message that
// fails its checks ends the run, not only the connection (one connection
// carries one run): an OUTPUT that announces a payload (OUTPUT and END
// carry none) is answered with ERROR code 6 in words, and the server exits
// with status 3.
TEST(Link, BadMessageAfterWelcomeEndsTheServer) {
  const fs::path dir = fresh_dir("bad_after_welcome");
  KillOnExit guard;
  const Process server = start_server(dir, "tcp://127.0.0.1:0");
  guard.pids.push_back(server.pid);
  const std::string address = wait_for_address(dir / "address", server);
  ASSERT_FALSE(address.empty());
  int fd = -1;
  winnow_wire_error err{};
  ASSERT_EQ(winnow_dial(address.c_str(), 10.0, &fd, &err), WINNOW_OK) << err.text;
  send_raw(fd, hello_bytes("raw test client"));
  winnow_wire_header h{};
  std::uint8_t* payload = nullptr;
  ASSERT_EQ(winnow_receive_message(fd, 1 << 20, 30.0, &h, &payload, &err), WINNOW_OK) << err.text;
  EXPECT_EQ(h.type, WINNOW_MSG_WELCOME);
  std::free(payload);
  payload = nullptr;
  // An OUTPUT header announcing 8 bytes, and the 8 bytes.
  winnow_wire_header output{WINNOW_PROTOCOL_VERSION, WINNOW_MSG_OUTPUT, 0, 8, 0};
  std::vector<std::uint8_t> bytes(WINNOW_WIRE_HEADER_SIZE + 8, 0);
  winnow_wire_encode_header(&output, bytes.data());
  send_raw(fd, bytes);
  ASSERT_EQ(winnow_receive_message(fd, 1 << 20, 30.0, &h, &payload, &err), WINNOW_OK) << err.text;
  ASSERT_EQ(h.type, WINNOW_MSG_ERROR);
  winnow_msg_error e{};
  ASSERT_EQ(winnow_wire_decode_error(payload, h.length, &e, &err), WINNOW_OK) << err.text;
  EXPECT_EQ(e.code, unsigned(WINNOW_ERR_PROTOCOL));
  EXPECT_NE(std::string(e.text, e.text_length).find("OUTPUT announces a payload of 8 bytes; it carries none"),
            std::string::npos)
      << std::string(e.text, e.text_length);
  std::free(payload);
  winnow_socket_close(fd);
  const int server_status = wait_for(server, 60.0);
  EXPECT_TRUE(WIFEXITED(server_status) && WEXITSTATUS(server_status) == 3) << read_text(server.err);
  fs::remove_all(dir);
}
