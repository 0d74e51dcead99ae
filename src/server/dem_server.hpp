#pragma once
// `winnow dem serve CASE`: the DEM side of a coupled run (docs/protocol.md,
// "The conversation"). Listens (loopback unless the case or the command line
// says otherwise), accepts the CFD client's connection(s), receives the
// mesh, then per CFD step receives the fluid fields, advances the particles
// through the step in sub-steps (src/coupling) and sends the cell results
// back, writing its output after each reply, while the CFD side computes.
//
// If the client vanishes, times out or sends something malformed, the
// server says which message of which step it was waiting for, writes a
// checkpoint (OUTPUT/checkpoint.wnc) and returns a non-zero exit status.
#include <cstdio>
#include <string>

#include "formats/case_file.hpp"

namespace winnow {

struct ServeOptions {
  std::string listen;            // overrides [link] listen when not empty
  std::string address_file;      // the bound address is written here once listening
  std::string output_directory;  // overrides [output] directory when not empty
  std::string restart_file;      // continue from this checkpoint when not empty
  double end_time = 0.0;         // overrides [simulation] end_time when > 0
  // The end time the progress line counts towards when > 0: the CFD
  // client's (winnow run passes its own; the server's end time is then only
  // a backstop past it). Otherwise the server's end time.
  double progress_end_time = 0.0;
};

// Exit statuses of serve_dem_case.
constexpr int kServeDone = 0;         // the client sent END, or the end time was reached
constexpr int kServeLinkFailed = 3;   // the link failed mid-run; a checkpoint was written

// Runs the server until the run ends; returns an exit status. Throws
// (CaseError, std::runtime_error) for problems found before any client
// connected: a bad address, a missing token, an unreadable checkpoint.
// Takes the case by value: its spheres are released once the system holds
// them (pass std::move(c) when the caller is done with it).
int serve_dem_case(DemCase c, const ServeOptions& options, std::FILE* log);

// The shared secret from WINNOW_TOKEN, else the contents of the file named
// by WINNOW_TOKEN_FILE (link/token.h, the client library's rule); "" if
// neither is set. Throws std::runtime_error for an unreadable or oversized
// token.
std::string server_token();

}  // namespace winnow
