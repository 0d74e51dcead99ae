#pragma once
// The DEM server as a child process of `winnow run`: started in its own
// process group (so a Ctrl-C at the terminal reaches only `winnow run`,
// which then ends the run through the protocol and lets the server write
// its checkpoint), with its output in a log file. Every wait is bounded.
#include <string>
#include <sys/types.h>
#include <vector>

namespace winnow {

class ServerProcess {
 public:
  // Starts `argv` (argv[0] the executable) with stdout and stderr to `log_path`.
  ServerProcess(const std::vector<std::string>& argv, const std::string& log_path);
  ~ServerProcess();  // kills the server if it is still running
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  // Waits for the server to write `address_file` (one line); throws
  // std::runtime_error with the log's last lines if it exits first or
  // `timeout` seconds pass.
  std::string wait_for_address(const std::string& address_file, double timeout);
  // Waits up to `timeout` seconds for the server to exit; returns its exit
  // status (128 + signal if killed by one), or kills it and returns -1.
  int wait(double timeout);
  // The last `lines` lines of the server's log, for error messages.
  std::string log_tail(int lines) const;

 private:
  pid_t pid_ = -1;
  std::string log_path_;
};

}  // namespace winnow
