#include "app/view_server.hpp"

#include <httplib.h>
#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "app/view_files.hpp"
#include "app/view_frames.hpp"
#include "core/errors.hpp"
#include "io/csv_reader.hpp"
#include "io/run_json.hpp"

namespace granseg {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// A file's whole text; empty when it cannot be read.
std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The text up to its last line break: a row being appended is left out until whole.
std::string whole_lines(std::string text) {
  const auto nl = text.rfind('\n');
  text.resize(nl == std::string::npos ? 0 : nl + 1);
  return text;
}

// A CSV file as {columns, rows} of numbers (a cell that is not a number is null).
json csv_json(const fs::path& file, std::size_t from, std::size_t& total) {
  const auto cells = parse_csv(whole_lines(slurp(file)), file.string());
  json columns = json::array(), rows = json::array();
  total = cells.empty() ? 0 : cells.size() - 1;
  if (!cells.empty())
    for (const auto& c : cells[0]) columns.push_back(c);
  for (std::size_t r = 1 + from; r < cells.size(); ++r) {
    json row = json::array();
    for (const auto& c : cells[r]) {
      char* end = nullptr;
      const double v = std::strtod(c.c_str(), &end);
      if (c.empty() || end != c.c_str() + c.size()) row.push_back(nullptr);
      else row.push_back(v);
    }
    rows.push_back(std::move(row));
  }
  return {{"columns", columns}, {"rows", rows}};
}

std::string content_type(const fs::path& p) {
  static const std::map<std::string, std::string> types{
      {".html", "text/html; charset=utf-8"}, {".js", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},   {".png", "image/png"},
      {".json", "application/json"},         {".csv", "text/csv; charset=utf-8"},
      {".toml", "text/plain; charset=utf-8"}, {".xyz", "text/plain; charset=utf-8"},
      {".vtp", "application/xml"},           {".md", "text/plain; charset=utf-8"},
      {".txt", "text/plain; charset=utf-8"}, {".mp4", "video/mp4"}};
  const auto it = types.find(p.extension().string());
  return it == types.end() ? "application/octet-stream" : it->second;
}

// What changes when a run writes: sizes and modification times of its files.
std::string run_signature(const fs::path& run) {
  std::string sig;
  for (const char* name : {"series.csv", "profiles.csv", "run.json", "snapshots"}) {
    std::error_code ec;
    const fs::path p = run / name;
    const auto t = fs::last_write_time(p, ec);
    const auto n = fs::is_regular_file(p, ec) ? fs::file_size(p, ec) : 0;
    sig += fmt::format("{}:{}:{};", name, ec ? 0 : t.time_since_epoch().count(), n);
  }
  return sig;
}

constexpr std::size_t kCachedFrames = 6;
constexpr std::size_t kThreads = 32;
constexpr auto kEventPoll = std::chrono::milliseconds(200);
constexpr int kHeartbeatPolls = 5;      // a comment line every second finds a client that left
constexpr int kStreamPolls = 150;       // an event stream lasts 30 s; the browser reconnects

}  // namespace

struct ViewServer::Impl {
  fs::path root, page;
  httplib::Server http;
  std::atomic<bool> stopping{false};
  bool loopback = true;  // bound to this machine only: requests must name it in their Host

  std::mutex mutex;  // guards the caches
  std::map<std::string, std::pair<fs::file_time_type, std::shared_ptr<const ViewGeometry>>> geometries;
  std::deque<std::pair<std::string, std::shared_ptr<const std::string>>> frames;

  static void fail(httplib::Response& res, int status, const std::string& what) {
    res.status = status;
    res.set_content(json{{"error", what}}.dump(), "application/json");
  }

  // The run folder named by parameter `run` ("" is the root); nullopt after writing
  // the error response.
  std::optional<fs::path> run_param(const httplib::Request& req, httplib::Response& res) {
    const std::string rel = req.has_param("run") ? req.get_param_value("run") : "";
    auto dir = resolve_under(root, rel);
    if (!dir || !fs::is_directory(*dir)) {
      fail(res, 404, "no such run folder");
      return std::nullopt;
    }
    return dir;
  }

  std::shared_ptr<const ViewGeometry> geometry(const fs::path& run) {
    const fs::path cfg = run / "config.toml";
    std::error_code ec;
    const auto t = fs::last_write_time(cfg, ec);
    if (ec) return nullptr;
    {
      std::lock_guard lock(mutex);
      auto it = geometries.find(run.string());
      if (it != geometries.end() && it->second.first == t) return it->second.second;
    }
    auto g = std::make_shared<const ViewGeometry>(read_view_geometry(cfg));
    std::lock_guard lock(mutex);
    geometries[run.string()] = {t, g};
    return g;
  }

  std::shared_ptr<const std::string> frame(const ViewGeometry& g, const fs::path& xyz, long long cycle) {
    std::error_code ec;
    const auto t = fs::last_write_time(xyz, ec);
    const auto n = fs::file_size(xyz, ec);
    if (ec) return nullptr;
    const std::string key = fmt::format("{}|{}|{}", xyz.string(), t.time_since_epoch().count(), n);
    {
      std::lock_guard lock(mutex);
      for (const auto& [k, f] : frames)
        if (k == key) return f;
    }
    auto f = std::make_shared<const std::string>(encode_frame(g, xyz, static_cast<double>(cycle)));
    std::lock_guard lock(mutex);
    frames.emplace_back(key, f);
    if (frames.size() > kCachedFrames) frames.pop_front();
    return f;
  }

  void page_file(const std::string& name, httplib::Response& res) {
    const auto p = resolve_under(page, name);
    if (!p || !fs::is_regular_file(*p)) return fail(res, 404, "not found");
    res.set_content(slurp(*p), content_type(*p));
  }

  void routes();
};

void ViewServer::Impl::routes() {
  // A thread per open connection: a page holds an event stream and up to six keep-alive
  // connections, and a few pages may be open at once.
  http.new_task_queue = [] { return new httplib::ThreadPool(kThreads); };
  http.set_payload_max_length(1 << 16);
  // A page from elsewhere that rebinds its own host name to 127.0.0.1 sends that name as
  // Host: a server for this machine only answers the names of this machine.
  http.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    if (!loopback) return httplib::Server::HandlerResponse::Unhandled;
    std::string host = req.get_header_value("Host");
    const auto colon = host.rfind(':');
    if (colon != std::string::npos && host.find(']', colon) == std::string::npos) host.resize(colon);
    if (host == "127.0.0.1" || host == "localhost" || host == "[::1]") return httplib::Server::HandlerResponse::Unhandled;
    fail(res, 403, "this server answers requests for 127.0.0.1 and localhost only");
    return httplib::Server::HandlerResponse::Handled;
  });
  http.set_default_headers({{"X-Content-Type-Options", "nosniff"}, {"Cache-Control", "no-store"},
                            {"Referrer-Policy", "no-referrer"}});
  http.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
    std::string what = "internal error";
    int status = 500;
    try {
      std::rethrow_exception(ep);
    } catch (const InputError& e) {
      what = e.what();
      status = 422;  // a file of the run that does not parse (yet)
    } catch (const std::exception& e) {
      what = e.what();
    }
    fail(res, status, what);
  });

  http.Get("/", [this](const httplib::Request&, httplib::Response& res) { page_file("index.html", res); });
  http.Get(R"(/(view\.js|view3d\.js|view\.css))", [this](const httplib::Request& req, httplib::Response& res) {
    page_file(req.matches[1], res);
  });

  http.Get("/api/list", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(json{{"root", root.filename().string()}, {"runs", find_runs(root)}, {"figures", find_figures(root)}}
                        .dump(),
                    "application/json");
  });

  http.Get("/api/run", [this](const httplib::Request& req, httplib::Response& res) {
    const auto run = run_param(req, res);
    if (!run) return;
    json out{{"now", iso_time_now()}, {"snapshots", snapshot_cycles(*run)}, {"geometry", nullptr},
             {"status", nullptr}};
    try {
      if (const auto g = geometry(*run)) out["geometry"] = geometry_json(*g);
    } catch (const InputError& e) {  // a config.toml this granseg does not read: curves and status still
      out["geometry_error"] = e.what();
    }
    const json status = json::parse(slurp(*run / "run.json"), nullptr, false);
    if (!status.is_discarded()) out["status"] = status;
    res.set_content(out.dump(), "application/json");
  });

  const auto csv_route = [this](const char* file) {
    return [this, file](const httplib::Request& req, httplib::Response& res) {
      const auto run = run_param(req, res);
      if (!run) return;
      std::size_t from = 0;
      if (req.has_param("from")) {
        const std::string f = req.get_param_value("from");
        char* end = nullptr;
        const unsigned long long v = std::strtoull(f.c_str(), &end, 10);
        if (f.empty() || end != f.c_str() + f.size() || f.front() == '-') return fail(res, 400, "from must be a row number");
        from = static_cast<std::size_t>(v);
      }
      std::error_code ec;
      if (!fs::is_regular_file(*run / file, ec)) return fail(res, 404, fmt::format("no {}", file));
      std::size_t total = 0;
      json out = csv_json(*run / file, from, total);
      bool reset = false;
      if (from > total) {  // the file was cut back (a resumed run): start again
        out = csv_json(*run / file, 0, total);
        reset = true;
      }
      out["total"] = total;
      out["reset"] = reset;
      res.set_content(out.dump(), "application/json");
    };
  };
  http.Get("/api/series", csv_route("series.csv"));
  http.Get("/api/profiles", csv_route("profiles.csv"));

  http.Get("/api/frame", [this](const httplib::Request& req, httplib::Response& res) {
    const auto run = run_param(req, res);
    if (!run) return;
    const std::string c = req.has_param("cycle") ? req.get_param_value("cycle") : "";
    char* end = nullptr;
    const long long cycle = std::strtoll(c.c_str(), &end, 10);
    if (c.empty() || end != c.c_str() + c.size() || cycle < 0) return fail(res, 400, "cycle must be a snapshot cycle");
    const auto g = geometry(*run);
    if (!g) return fail(res, 404, "no config.toml in this run");
    const auto f = frame(*g, snapshot_path(*run, cycle), cycle);
    if (!f) return fail(res, 404, "no such snapshot");
    res.set_content(*f, "application/octet-stream");
  });

  http.Get("/api/events", [this](const httplib::Request& req, httplib::Response& res) {
    const auto run = run_param(req, res);
    if (!run) return;
    res.set_header("X-Accel-Buffering", "no");
    auto polls = std::make_shared<int>(0);
    auto last = std::make_shared<std::string>();
    res.set_chunked_content_provider("text/event-stream", [this, dir = *run, polls, last](std::size_t, httplib::DataSink& sink) {
      if (*polls > 0) std::this_thread::sleep_for(kEventPoll);
      if (stopping || ++*polls > kStreamPolls) {
        sink.done();
        return true;
      }
      std::string msg;
      if (*polls == 1) msg = "retry: 1000\n\n";
      const std::string sig = run_signature(dir);
      if (sig != *last) {
        *last = sig;
        msg += "event: change\ndata: {}\n\n";
      } else if (*polls % kHeartbeatPolls == 0) {
        msg += ": alive\n\n";
      }
      return msg.empty() || sink.write(msg.data(), msg.size());
    });
  });

  http.Get("/files/(.*)", [this](const httplib::Request& req, httplib::Response& res) {
    const auto p = resolve_under(root, std::string(req.matches[1]));
    if (!p || !fs::is_regular_file(*p)) return fail(res, 404, "not found");
    res.set_content(slurp(*p), content_type(*p));
  });
}

ViewServer::ViewServer(const fs::path& dir, const fs::path& page_dir) : impl_(std::make_unique<Impl>()) {
  std::error_code ec;
  impl_->root = fs::canonical(dir, ec);
  if (ec || !fs::is_directory(impl_->root)) throw InputError(fmt::format("view: {} is not a folder", dir.string()));
  impl_->page = fs::canonical(page_dir, ec);
  if (ec) throw InputError(fmt::format("view: the page folder {} is missing", page_dir.string()));
  impl_->routes();
}

ViewServer::~ViewServer() = default;

int ViewServer::bind(const std::string& host, int port) {
  impl_->loopback = host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
  const int got = port == 0 ? impl_->http.bind_to_any_port(host) : (impl_->http.bind_to_port(host, port) ? port : -1);
  if (got <= 0) throw InputError(fmt::format("view: cannot listen on {}:{} (in use, or not an address of this machine)", host, port));
  return got;
}

void ViewServer::listen() { impl_->http.listen_after_bind(); }

void ViewServer::stop() {
  impl_->stopping = true;
  impl_->http.stop();
}

}  // namespace granseg
