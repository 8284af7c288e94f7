#pragma once
// run.json: what a run is and how far it got.
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace granseg {

struct RunInfo {
  std::string version, git_commit, status;  // status: running, finished, stopped, failed
  std::uint64_t seed = 0;
  int threads = 0;
  std::string start_time, end_time;  // ISO 8601 UTC; an empty end_time is written as null
  double cycles_done = 0, cycles_planned = 0;
  std::string message;  // why it failed or stopped; empty otherwise
  // More numbers, written as top-level members after the fixed ones; their names must
  // differ from the fixed members' (std::invalid_argument otherwise).
  std::vector<std::pair<std::string, double>> extra;
};

// The JSON object (strings escaped, invalid UTF-8 replaced by U+FFFD, non-finite
// numbers as null), ending in a newline.
std::string format_run_json(const RunInfo& info);

// Writes it with write_file_atomic (OutputError on failure).
void write_run_json(const std::filesystem::path& file, const RunInfo& info);

// The status a run.json records ("running", "finished", ...); empty when the file is
// missing, unreadable or has none.
std::string read_run_status(const std::filesystem::path& run_json);

// The current time in UTC, e.g. 2024-05-01T12:34:56Z.
std::string iso_time_now();

}  // namespace granseg
