// granseg view's server (app/view_server.hpp) on a hand-made run folder, through raw
// sockets so that the requests go out exactly as written: paths out of the folder
// (`..`, encoded, absolute, through symlinks) and hidden files refused, malformed
// requests answered and survived, a client leaving an event stream, a snapshot that does
// not parse, a CSV row not yet whole; and the binary frame's bytes.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "app/view_files.hpp"
#include "app/view_server.hpp"
#include "support/test_support.hpp"

using namespace granseg;
using granseg::testing::TempDir;
namespace fs = std::filesystem;

namespace {

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

const char* kSnapshot =
    "2\n"
    "Lattice=\"20 0 0 0 1 0 0 0 20\" Properties=species:S:1:pos:R:3:id:I:1:radius:R:1:velo:R:3:omega:R:3 "
    "cycle=10 time=25 dimension=2 pbc=\"F F F\"\n"
    "Sm 1.5 0 2.5 0 0.5 0 0 0 0 0 0\n"
    "La 4 0 3.25 1 0.7 0 0 0 0 0 0\n";

int connect_to(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// Reads until `needle` has arrived, the peer closes, or `ms` milliseconds have passed.
std::string read_until(int fd, const std::string& needle, int ms) {
  std::string out;
  char buf[4096];
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
  pollfd p{fd, POLLIN, 0};
  while (out.find(needle) == std::string::npos) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now()).count();
    if (left <= 0 || ::poll(&p, 1, static_cast<int>(left)) <= 0) break;
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n <= 0) break;
    out.append(buf, static_cast<std::size_t>(n));
  }
  return out;
}

// Sends `raw` as it is and returns the answer: its head and Content-Length bytes of body
// (or what came before the server closed, or 3 s passed).
std::string raw_request(int port, const std::string& raw) {
  const int fd = connect_to(port);
  if (fd < 0) return "";
  (void)!::write(fd, raw.data(), raw.size());
  std::string out = read_until(fd, "\r\n\r\n", 3000);
  const auto head_end = out.find("\r\n\r\n");
  const auto cl = out.find("Content-Length: ");
  if (head_end != std::string::npos && cl != std::string::npos && cl < head_end) {
    const std::size_t want = head_end + 4 + std::stoul(out.substr(cl + 16));
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(3);
    char buf[65536];
    pollfd p{fd, POLLIN, 0};
    while (out.size() < want && std::chrono::steady_clock::now() < end && ::poll(&p, 1, 3000) > 0) {
      const ssize_t n = ::read(fd, buf, sizeof buf);
      if (n <= 0) break;
      out.append(buf, static_cast<std::size_t>(n));
    }
  }
  ::close(fd);
  return out;
}

std::string get(int port, const std::string& target) {
  return raw_request(port, "GET " + target + " HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n");
}

int status_of(const std::string& response) {
  if (response.rfind("HTTP/1.1 ", 0) != 0) return -1;
  return std::stoi(response.substr(9, 3));
}

std::string body_of(const std::string& response) {
  const auto at = response.find("\r\n\r\n");
  return at == std::string::npos ? "" : response.substr(at + 4);
}

class ViewServerTest : public ::testing::Test {
 protected:
  TempDir tmp{"granseg-view"};
  fs::path root = tmp / "run";
  std::unique_ptr<ViewServer> server;
  std::thread serving;
  int port = 0;

  void SetUp() override {
    write(root / "config.toml", "[system]\nwidth = 20\n[base]\nteeth = 2\n");
    write(root / "run.json", R"({"status": "running", "cycles_done": 10, "cycles_planned": 100})");
    write(root / "series.csv", "cycle,com_large_x\n0,10.5\n10,9.25\n20,");  // the last row is not whole yet
    write(root / "snapshots" / "00000010.xyz", kSnapshot);
    write(root / "snapshots" / "00000030.xyz", "5\nLattice=\"20 0 0 0 1 0 0 0 20\" Properties=spec");
    write(root / "snapshots" / ".00000040.xyz.tmp-1-2", kSnapshot);
    write(root / ".hidden", "HIDDEN-TOKEN");
    write(tmp / "secret" / "secret.txt", "SECRET-TOKEN");
    write(tmp / "run-other" / "series.csv", "cycle\n");
    fs::create_directory_symlink(tmp / "secret", root / "escape");
    fs::create_symlink(tmp / "secret" / "secret.txt", root / "escape.txt");
    fs::create_symlink(root / "config.toml", root / "inside.toml");
    server = std::make_unique<ViewServer>(root, fs::path(GRANSEG_SOURCE_DIR) / "share" / "view");
    port = server->bind("127.0.0.1", 0);
    serving = std::thread([this] { server->listen(); });
  }
  void TearDown() override {
    server->stop();
    serving.join();
  }
};

}  // namespace

TEST(ViewFiles, ResolveUnderKeepsInside) {
  TempDir tmp{"granseg-view-files"};
  const fs::path root = fs::canonical(tmp.path());
  write(root / "a" / "b.txt", "x");
  write(root / "a" / ".tmp", "x");
  EXPECT_EQ(resolve_under(root, "a/b.txt"), root / "a" / "b.txt");
  EXPECT_EQ(resolve_under(root, ""), root);
  for (const char* bad : {"../a", "a/../a/b.txt", "/etc/passwd", "a//b.txt", "./a", "a/.tmp", "a\\b.txt",
                          "a/b.txt/", "missing"})
    EXPECT_FALSE(resolve_under(root, bad)) << bad;
  EXPECT_FALSE(resolve_under(root, std::string_view("a/b.txt\0x", 9)));
  // A sibling whose name starts with the root's is outside.
  write(fs::path(root.string() + "-x") / "f", "x");
  fs::create_symlink(fs::path(root.string() + "-x"), root / "sib");
  EXPECT_FALSE(resolve_under(root, "sib/f"));
  fs::remove_all(root.string() + "-x");
}

TEST(ViewFiles, FindsTheRunsAndFiguresOfAnEnsemble) {
  TempDir tmp{"granseg-view-files"};
  const fs::path root = fs::canonical(tmp.path()) / "ens";
  write(root / "run-01" / "series.csv", "cycle\n");
  write(root / "run-02" / "run.json", "{}");
  write(root / "mean" / "series.csv", "cycle\n");
  write(root / "mean" / "figures" / "com.png", "png");
  write(root / "paper" / "fig2" / "ensemble" / "run-01" / "series.csv", "cycle\n");  // four levels down
  write(root / "run-01" / "snapshots" / "x" / "series.csv", "cycle\n");
  write(root / ".hidden" / "series.csv", "cycle\n");
  write(root / "notes" / "readme.txt", "x");
  write(tmp / "outside" / "series.csv", "cycle\n");
  fs::create_directory_symlink(tmp / "outside", root / "link-out");
  EXPECT_EQ(find_runs(root), (std::vector<std::string>{"mean", "run-01", "run-02"}));
  EXPECT_EQ(find_figures(root), (std::vector<std::string>{"mean/figures/com.png"}));
  write(root / "series.csv", "cycle\n");
  EXPECT_EQ(find_runs(root).front(), "");
}

TEST(ViewFiles, SnapshotCyclesSkipTemporaries) {
  TempDir tmp{"granseg-view-files"};
  write(tmp / "snapshots" / "00000020.xyz", "");
  write(tmp / "snapshots" / "00000005.xyz", "");
  write(tmp / "snapshots" / ".00000030.xyz.tmp-4-1", "");
  write(tmp / "snapshots" / "00000005.vtp", "");
  EXPECT_EQ(snapshot_cycles(tmp.path()), (std::vector<long long>{5, 20}));
}

TEST_F(ViewServerTest, RefusesPathsOutOfTheFolder) {
  for (const char* target :
       {"/files/../secret/secret.txt", "/files/%2e%2e/secret/secret.txt", "/files/%2E%2E%2Fsecret%2Fsecret.txt",
        "/files/..%2fsecret%2fsecret.txt", "/files//etc/passwd", "/files/%2Fetc%2Fpasswd",
        "/files/escape/secret.txt", "/files/escape.txt", "/files/.hidden", "/files/snapshots",
        "/files/snapshots/.00000040.xyz.tmp-1-2", "/files/", "/../secret/secret.txt", "/view.js/../../secret/secret.txt",
        "/api/run?run=..", "/api/run?run=%2e%2e", "/api/run?run=%2Ftmp", "/api/run?run=escape",
        "/api/series?run=..%2Frun-other", "/api/frame?run=escape&cycle=10", "/api/events?run=.."}) {
    const std::string r = get(port, target);
    EXPECT_NE(status_of(r), 200) << target << "\n" << r;
    EXPECT_NE(status_of(r), -1) << target << ": no answer";
    EXPECT_EQ(r.find("SECRET-TOKEN"), std::string::npos) << target;
    EXPECT_EQ(r.find("HIDDEN-TOKEN"), std::string::npos) << target;
    EXPECT_EQ(r.find("root:"), std::string::npos) << target;
  }
  // Inside the folder, a symlink that stays inside is served.
  EXPECT_EQ(status_of(get(port, "/files/inside.toml")), 200);
  EXPECT_EQ(body_of(get(port, "/files/config.toml")).substr(0, 8), "[system]");
}

TEST_F(ViewServerTest, AnswersBadRequestsAndKeepsServing) {
  EXPECT_EQ(status_of(raw_request(port, "GARBAGE\r\n\r\n")), 400);
  EXPECT_EQ(status_of(raw_request(port, "GET /api/list HTTP/9.9\r\n\r\n")), 400);
  EXPECT_NE(status_of(raw_request(port, "POST /api/list HTTP/1.1\r\nHost: localhost\r\nContent-Length: 3\r\nConnection: close\r\n\r\nabc")), 200);
  EXPECT_EQ(status_of(get(port, "/api/frame?run=&cycle=abc")), 400);
  EXPECT_EQ(status_of(get(port, "/api/frame?run=&cycle=-1")), 400);
  EXPECT_EQ(status_of(get(port, "/api/frame?run=&cycle=99")), 404);
  EXPECT_EQ(status_of(get(port, "/api/series?run=&from=x")), 400);
  EXPECT_EQ(status_of(get(port, "/nothing-here")), 404);
  // Another host name (DNS rebinding) is refused; this machine's names are answered.
  EXPECT_EQ(status_of(raw_request(port, "GET /api/list HTTP/1.1\r\nHost: evil.example:80\r\nConnection: close\r\n\r\n")), 403);
  EXPECT_EQ(status_of(raw_request(port, "GET /api/list HTTP/1.1\r\nHost: 127.0.0.1:8080\r\nConnection: close\r\n\r\n")), 200);
  // A client that leaves in the middle of its request's headers.
  const int fd = connect_to(port);
  ASSERT_GE(fd, 0);
  (void)!::write(fd, "GET /api/list HTTP/1.1\r\nHost: loc", 33);
  ::close(fd);
  const std::string list = get(port, "/api/list");
  ASSERT_EQ(status_of(list), 200) << list;
  const auto j = nlohmann::json::parse(body_of(list));
  EXPECT_EQ(j["runs"], nlohmann::json::array({""}));  // run-other lies beside the folder, not in it
}

TEST_F(ViewServerTest, ServesThePage) {
  const std::string index = get(port, "/");
  EXPECT_EQ(status_of(index), 200);
  EXPECT_NE(index.find("<canvas id=\"view2d\""), std::string::npos);
  EXPECT_NE(get(port, "/view.js").find("text/javascript"), std::string::npos);
  EXPECT_NE(get(port, "/view3d.js").find("text/javascript"), std::string::npos);
}

TEST_F(ViewServerTest, RunInfoListsWholeSnapshotsAndWholeRows) {
  const auto run = nlohmann::json::parse(body_of(get(port, "/api/run?run=")));
  EXPECT_EQ(run["snapshots"], (nlohmann::json{10, 30}));
  EXPECT_EQ(run["status"]["status"], "running");
  EXPECT_EQ(run["geometry"]["dimension"], 2);
  EXPECT_EQ(run["geometry"]["width"], 20.0);
  EXPECT_FALSE(run["geometry"]["base_s"].empty());
  const auto series = nlohmann::json::parse(body_of(get(port, "/api/series?run=")));
  EXPECT_EQ(series["total"], 2);
  EXPECT_EQ(series["rows"], (nlohmann::json{{0.0, 10.5}, {10.0, 9.25}}));
  const auto tail = nlohmann::json::parse(body_of(get(port, "/api/series?run=&from=1")));
  EXPECT_EQ(tail["rows"], (nlohmann::json{{10.0, 9.25}}));
  // A file cut back (a resumed run) starts the reader again from row 0.
  const auto cut = nlohmann::json::parse(body_of(get(port, "/api/series?run=&from=7")));
  EXPECT_TRUE(cut["reset"].get<bool>());
  EXPECT_EQ(cut["rows"].size(), 2u);
}

TEST_F(ViewServerTest, FrameIsCompactBinary) {
  const std::string r = get(port, "/api/frame?run=&cycle=10");
  ASSERT_EQ(status_of(r), 200) << r;
  const std::string b = body_of(r);
  ASSERT_EQ(b.size(), 24u + 2 * 17);
  EXPECT_EQ(b.substr(0, 4), "GSF1");
  std::uint32_t n = 0;
  double cycle = 0;
  float xyzr[8];
  std::memcpy(&n, b.data() + 4, 4);
  std::memcpy(&cycle, b.data() + 8, 8);
  std::memcpy(xyzr, b.data() + 24, sizeof xyzr);
  EXPECT_EQ(n, 2u);
  EXPECT_EQ(cycle, 10.0);
  EXPECT_EQ(xyzr[0], 1.5f);
  EXPECT_EQ(xyzr[1], 0.0f);
  EXPECT_EQ(xyzr[2], 2.5f);
  EXPECT_EQ(xyzr[3], 0.5f);
  EXPECT_EQ(xyzr[4], 4.0f);
  EXPECT_EQ(xyzr[6], 3.25f);
  EXPECT_EQ(xyzr[7], 0.7f);
  EXPECT_EQ(b[24 + 32], 0);
  EXPECT_EQ(b[24 + 33], 1);
}

TEST_F(ViewServerTest, SnapshotThatDoesNotParseIsAnErrorNotACrash) {
  const std::string r = get(port, "/api/frame?run=&cycle=30");
  EXPECT_EQ(status_of(r), 422) << r;
  EXPECT_EQ(status_of(get(port, "/api/frame?run=&cycle=10")), 200);
  // A config.toml that does not parse leaves the run without geometry, not without answers.
  write(root / "config.toml", "[system]\nwidth = \"wide\"\n");
  const auto run = nlohmann::json::parse(body_of(get(port, "/api/run?run=")));
  EXPECT_TRUE(run["geometry"].is_null());
  EXPECT_NE(run["geometry_error"].get<std::string>().find("width"), std::string::npos) << run.dump();
  EXPECT_EQ(run["snapshots"], (nlohmann::json{10, 30}));
}

TEST_F(ViewServerTest, EventStreamReportsChangesAndSurvivesALeavingClient) {
  // A client that reads the first event and goes away mid-stream.
  for (int k = 0; k < 3; ++k) {
    const int fd = connect_to(port);
    ASSERT_GE(fd, 0);
    const std::string req = "GET /api/events?run= HTTP/1.1\r\nHost: localhost\r\n\r\n";
    (void)!::write(fd, req.data(), req.size());
    const std::string first = read_until(fd, "event: change", 3000);
    EXPECT_NE(first.find("text/event-stream"), std::string::npos) << first;
    EXPECT_NE(first.find("event: change"), std::string::npos) << first;
    ::close(fd);
  }
  // A client that stays hears of a new row.
  const int fd = connect_to(port);
  ASSERT_GE(fd, 0);
  const std::string req = "GET /api/events?run= HTTP/1.1\r\nHost: localhost\r\n\r\n";
  (void)!::write(fd, req.data(), req.size());
  EXPECT_NE(read_until(fd, "event: change", 3000).find("event: change"), std::string::npos);
  std::ofstream(root / "series.csv", std::ios::app) << "5.5\n";
  const std::string next = read_until(fd, "event: change", 3000);
  ::close(fd);
  EXPECT_NE(next.find("event: change"), std::string::npos) << next;
  EXPECT_EQ(status_of(get(port, "/api/list")), 200);
  const auto series = nlohmann::json::parse(body_of(get(port, "/api/series?run=")));
  EXPECT_EQ(series["total"], 3);
}
