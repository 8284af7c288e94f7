// `granseg sweep` under mpirun: rank 0 keeps the work queue, every rank (rank 0 too)
// runs one `granseg run` child at a time.
//
//   worker -> 0   tag kRequest: {index of the run it just ended or -1, its exit code}
//   0 -> worker   tag kTask: "index\0arg\0arg..." (the run to do next), or an empty
//                 message: no more work, leave
//
// Rank 0 hands out runs in the order prepare() gives (longest first), so the ranks pull
// work as they become free. It polls for requests and for its own child, sleeping a
// little between polls instead of spinning in a blocking receive (OpenMPI busy-waits),
// so it takes no core from the runs. A rank that dies loses its current run only in the
// sense that matters here: that run's directory is not "finished", and rerunning the
// sweep redoes it (mpirun itself ends the job when a rank dies).
#ifdef GRANSEG_HAVE_MPI

// Only the C API is used: leave out the deprecated C++ bindings (and their warnings).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <exception>
#include <functional>
#include <string>
#include <thread>
#include <vector>

namespace granseg::sweep_detail {

// Defined in cmd_sweep.cpp (this feature has no private header; both files declare them).
pid_t spawn_run(const std::vector<std::string>& args, int threads);
int exit_code_of(int wait_status);
bool run_mpi_queue(const std::function<std::vector<std::vector<std::string>>()>& prepare,
                   const std::function<void(std::size_t, int)>& report, const std::function<void()>& finish);

namespace {

constexpr int kRequest = 1, kTask = 2;

struct MpiSession {
  MpiSession() {
    int started = 0;
    MPI_Initialized(&started);
    if (!started) MPI_Init(nullptr, nullptr);
  }
  ~MpiSession() {
    int done = 0;
    MPI_Finalized(&done);
    if (!done) MPI_Finalize();
  }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};

std::vector<char> encode(std::size_t index, const std::vector<std::string>& args) {
  std::vector<char> out;
  auto put = [&](const std::string& s) { out.insert(out.end(), s.begin(), s.end()); out.push_back('\0'); };
  put(std::to_string(index));
  for (const auto& a : args) put(a);
  return out;
}

std::vector<std::string> decode(const std::vector<char>& buf) {
  std::vector<std::string> out;
  std::string cur;
  for (const char c : buf) {
    if (c == '\0') { out.push_back(cur); cur.clear(); }
    else cur += c;
  }
  return out;
}

int run_child(const std::vector<std::string>& args, int threads) {
  try {
    const pid_t pid = spawn_run(args, threads);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0)
      if (errno != EINTR) return 1;
    return exit_code_of(status);
  } catch (const std::exception& e) {
    fmt::print(stderr, "granseg sweep: {}\n", e.what());
    return 127;
  }
}

// Threads per run: the node's cores shared by the ranks on that node.
int threads_per_run() {
  MPI_Comm node;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
  int on_node = 1;
  MPI_Comm_size(node, &on_node);
  MPI_Comm_free(&node);
  const int cores = std::max(1, static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN)));
  return std::max(1, cores / on_node);
}

void worker(int threads) {
  long long last[2] = {-1, 0};
  for (;;) {
    MPI_Send(last, 2, MPI_LONG_LONG, 0, kRequest, MPI_COMM_WORLD);
    MPI_Status st;
    MPI_Probe(0, kTask, MPI_COMM_WORLD, &st);
    int n = 0;
    MPI_Get_count(&st, MPI_CHAR, &n);
    std::vector<char> buf(static_cast<std::size_t>(n));
    MPI_Recv(buf.data(), n, MPI_CHAR, 0, kTask, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (n == 0) return;
    std::vector<std::string> args = decode(buf);
    const long long index = std::stoll(args.front());
    args.erase(args.begin());
    last[0] = index;
    last[1] = run_child(args, threads);
  }
}

void coordinator(int ranks, int threads, const std::function<std::vector<std::vector<std::string>>()>& prepare,
                 const std::function<void(std::size_t, int)>& report, const std::function<void()>& finish) {
  std::vector<std::vector<std::string>> tasks;
  std::exception_ptr error;
  try {
    tasks = prepare();
  } catch (...) {
    error = std::current_exception();  // the workers are still told to leave below
  }
  std::size_t next = 0;
  int workers = ranks - 1;
  pid_t local = -1;
  std::size_t local_index = 0;
  while (workers > 0 || local > 0 || next < tasks.size()) {
    bool busy = false;
    if (local < 0 && next < tasks.size()) {
      try {
        local = spawn_run(tasks[next], threads);
        local_index = next;
      } catch (const std::exception& e) {
        fmt::print(stderr, "granseg sweep: {}\n", e.what());
        report(next, 127);
      }
      ++next;
      busy = true;
    }
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, kRequest, MPI_COMM_WORLD, &flag, &st);
    if (flag) {
      long long msg[2];
      MPI_Recv(msg, 2, MPI_LONG_LONG, st.MPI_SOURCE, kRequest, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (msg[0] >= 0) report(static_cast<std::size_t>(msg[0]), static_cast<int>(msg[1]));
      if (next < tasks.size()) {
        const std::vector<char> buf = encode(next, tasks[next]);
        ++next;
        MPI_Send(buf.data(), static_cast<int>(buf.size()), MPI_CHAR, st.MPI_SOURCE, kTask, MPI_COMM_WORLD);
      } else {
        MPI_Send(nullptr, 0, MPI_CHAR, st.MPI_SOURCE, kTask, MPI_COMM_WORLD);
        --workers;
      }
      busy = true;
    }
    if (local > 0) {
      int status = 0;
      if (waitpid(local, &status, WNOHANG) == local) {
        report(local_index, exit_code_of(status));
        local = -1;
        busy = true;
      }
    }
    if (!busy) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (error) std::rethrow_exception(error);
  finish();
}

}  // namespace

// Returns false, having done nothing, when the job turns out to have a single rank.
bool run_mpi_queue(const std::function<std::vector<std::vector<std::string>>()>& prepare,
                   const std::function<void(std::size_t, int)>& report, const std::function<void()>& finish) {
  MpiSession session;
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  if (ranks < 2) return false;
  const int threads = threads_per_run();
  if (rank == 0) coordinator(ranks, threads, prepare, report, finish);
  else worker(threads);
  return true;
}

}  // namespace granseg::sweep_detail

#endif  // GRANSEG_HAVE_MPI
