#include "io/run_json.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <ctime>
#include <iterator>
#include <stdexcept>
#include <string_view>

#include <fmt/format.h>

#include "io/atomic_file.hpp"

namespace granseg {
namespace {

// Length of the valid UTF-8 sequence starting at s[i], or 0 if it is not one.
std::size_t utf8_length(std::string_view s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned c = b(i);
  std::size_t len = 0;
  unsigned lo = 0x80, hi = 0xBF;  // allowed range of the second byte
  if (c >= 0xC2 && c <= 0xDF) len = 2;
  else if (c >= 0xE0 && c <= 0xEF) {
    len = 3;
    if (c == 0xE0) lo = 0xA0;   // no overlong forms
    if (c == 0xED) hi = 0x9F;   // no surrogates
  } else if (c >= 0xF0 && c <= 0xF4) {
    len = 4;
    if (c == 0xF0) lo = 0x90;
    if (c == 0xF4) hi = 0x8F;   // nothing above U+10FFFF
  } else {
    return 0;
  }
  if (i + len > s.size()) return 0;
  if (b(i + 1) < lo || b(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < len; ++k)
    if (b(i + k) < 0x80 || b(i + k) > 0xBF) return 0;
  return len;
}

void append_string(std::string& out, std::string_view s) {
  out += '"';
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c >= 0x80) {
      // Messages can carry file names in any encoding; JSON must be UTF-8.
      if (const auto len = utf8_length(s, i); len > 0) {
        out.append(s.substr(i, len));
        i += len;
      } else {
        out += "\\ufffd";
        ++i;
      }
      continue;
    }
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      default:
        if (c < 0x20) fmt::format_to(std::back_inserter(out), "\\u{:04x}", c);
        else out += static_cast<char>(c);
    }
    ++i;
  }
  out += '"';
}

void append_number(std::string& out, double v) {
  if (std::isfinite(v)) fmt::format_to(std::back_inserter(out), "{}", v);
  else out += "null";  // JSON has no NaN or infinity
}

constexpr std::array<std::string_view, 10> fixed_names{
    "version", "git_commit", "status", "seed", "threads",
    "start_time", "end_time", "cycles_done", "cycles_planned", "message"};

}  // namespace

std::string format_run_json(const RunInfo& info) {
  std::string out = "{\n";
  auto key = [&](std::string_view name) {
    if (out.size() > 2) out += ",\n";
    out += "  ";
    append_string(out, name);
    out += ": ";
  };
  key("version"); append_string(out, info.version);
  key("git_commit"); append_string(out, info.git_commit);
  key("status"); append_string(out, info.status);
  key("seed"); out += std::to_string(info.seed);
  key("threads"); out += std::to_string(info.threads);
  key("start_time"); append_string(out, info.start_time);
  key("end_time");
  if (info.end_time.empty()) out += "null";
  else append_string(out, info.end_time);
  key("cycles_done"); append_number(out, info.cycles_done);
  key("cycles_planned"); append_number(out, info.cycles_planned);
  key("message"); append_string(out, info.message);
  for (std::size_t i = 0; i < info.extra.size(); ++i) {
    const auto& [name, value] = info.extra[i];
    const bool repeated =
        std::find(fixed_names.begin(), fixed_names.end(), name) != fixed_names.end() ||
        std::any_of(info.extra.begin(), info.extra.begin() + static_cast<std::ptrdiff_t>(i),
                    [&](const auto& e) { return e.first == name; });
    if (repeated) throw std::invalid_argument("run.json: member '" + name + "' given twice");
    key(name);
    append_number(out, value);
  }
  out += "\n}\n";
  return out;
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
  std::string text;
  try {
    text = read_file(run_json);
  } catch (const std::exception&) {
    return "";
  }
  const auto key = text.find("\"status\"");
  if (key == std::string::npos) return "";
  const auto colon = text.find(':', key);
  if (colon == std::string::npos) return "";
  const auto open = text.find('"', colon);
  if (open == std::string::npos) return "";
  const auto close = text.find('"', open + 1);
  return close == std::string::npos ? "" : text.substr(open + 1, close - open - 1);
}

}  // namespace granseg
