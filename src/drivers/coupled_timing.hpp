#pragma once
// The whole coupled step of `winnow run` in the reference paper's parts
// (He et al. 2020, Fig. 7; docs/performance.md, "Timing reports"), from the
// two sides' own reports: the client's cfd_timing.csv and the server's
// dem_timing.csv. The server's work happens while the client waits for its
// results, so the client's wait is split into the server's parts and what
// is left of it ("exchange.waiting"); the parts add up to the client's step.
#include <map>
#include <string>
#include <vector>

namespace winnow {

// The columns of the merged report, "other" (the client's untimed rest) after them.
const std::vector<std::string>& coupled_timing_parts();

// Reads both CSVs, writes the merged CSV and its JSON summary (with
// `facts`); steps missing from either side are left out. Returns the
// number of steps merged. Throws std::runtime_error if a file cannot be
// read or lacks a column.
long merge_coupled_timing(const std::string& client_csv, const std::string& server_csv, const std::string& out_csv,
                          const std::string& out_json, const std::map<std::string, double>& facts);

}  // namespace winnow
