#include "io/run_json.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <ctime>
#include <stdexcept>
#include <string_view>

#include <nlohmann/json.hpp>

#include "io/atomic_file.hpp"

namespace granseg {
namespace {

using Json = nlohmann::ordered_json;  // members in the order written

Json number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }  // JSON has no NaN or infinity

constexpr std::array<std::string_view, 10> fixed_names{
    "version", "git_commit", "status", "seed", "threads",
    "start_time", "end_time", "cycles_done", "cycles_planned", "message"};

}  // namespace

std::string format_run_json(const RunInfo& info) {
  Json j;
  j["version"] = info.version;
  j["git_commit"] = info.git_commit;
  j["status"] = info.status;
  j["seed"] = info.seed;
  j["threads"] = info.threads;
  j["start_time"] = info.start_time;
  j["end_time"] = info.end_time.empty() ? Json(nullptr) : Json(info.end_time);
  j["cycles_done"] = number(info.cycles_done);
  j["cycles_planned"] = number(info.cycles_planned);
  j["message"] = info.message;
  for (const auto& [name, value] : info.extra) {
    if (std::find(fixed_names.begin(), fixed_names.end(), name) != fixed_names.end() || j.contains(name))
      throw std::invalid_argument("run.json: member '" + name + "' given twice");
    j[name] = number(value);
  }
  // Messages can carry file names in any encoding; JSON must be UTF-8: invalid bytes
  // become U+FFFD.
  return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

void write_run_json(const std::filesystem::path& file, const RunInfo& info) {
  write_file_atomic(file, format_run_json(info));
}

std::string iso_time_now() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char buf[32];
  const std::size_t n = std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return std::string(buf, n);
}

std::string read_run_status(const std::filesystem::path& run_json) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(run_json, ec)) return "";
  try {
    const Json j = Json::parse(read_file(run_json), nullptr, false);
    if (j.is_object() && j.contains("status") && j["status"].is_string()) return j["status"].get<std::string>();
  } catch (const std::exception&) {
  }
  return "";
}

}  // namespace granseg
