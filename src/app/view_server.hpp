#pragma once
// The HTTP server behind `granseg view` (cpp-httplib): the page's files, and read-only
// JSON, binary frames and server-sent events about the runs under one directory.
//
//   GET /                    the page (index.html); /view.js, /view3d.js, /view.css: its other files
//   GET /api/list            the runs and PNG figures under the directory
//   GET /api/run?run=R       a run's geometry (null without config.toml), snapshot cycles,
//                            run.json (null when absent) and the server's time
//   GET /api/series?run=R&from=K   series.csv rows from row K on, with the row count
//   GET /api/profiles?run=R  profiles.csv
//   GET /api/frame?run=R&cycle=C   snapshot C as a binary frame (app/view_frames.hpp)
//   GET /api/events?run=R    server-sent events: one `change` event whenever series.csv,
//                            profiles.csv, run.json or the snapshots change
//   GET /files/PATH          a file under the directory as it is (no folder listings)
//
// R and PATH are relative to the directory and resolved by resolve_under: anything
// outside it, hidden, or missing is 404; a missing or malformed parameter is 400.
#include <filesystem>
#include <memory>
#include <string>

namespace granseg {

class ViewServer {
 public:
  ViewServer(const std::filesystem::path& dir, const std::filesystem::path& page_dir);
  ~ViewServer();
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  // Binds host:port (port 0: a free port) and returns the port; InputError when the
  // address cannot be bound.
  int bind(const std::string& host, int port);
  // Serves until stop() (from another thread).
  void listen();
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace granseg
