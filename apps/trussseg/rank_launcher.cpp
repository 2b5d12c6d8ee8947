#include "rank_launcher.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>
#include <vector>

#include "trussseg/core/environment_error.hpp"
#include "trussseg/core/error.hpp"

namespace trussseg::cli {

namespace {

// This process's arguments without --nproc and --master (and their values): what each rank runs.
std::vector<std::string> own_arguments_without_nproc() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  const std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> args;
  for (std::size_t at = 0; at < all.size();) {
    const std::size_t end = all.find('\0', at);
    args.push_back(all.substr(at, end - at));
    at = end == std::string::npos ? all.size() : end + 1;
  }
  std::vector<std::string> kept;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--nproc" || args[i] == "--master") {
      ++i;
      continue;
    }
    if (args[i].rfind("--nproc=", 0) == 0 || args[i].rfind("--master=", 0) == 0) continue;
    kept.push_back(args[i]);
  }
  return kept;
}

// A port that was free a moment ago on loopback (the kernel's choice for port 0).
int free_loopback_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof addr;
  const bool ok = fd >= 0 && ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
                  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0;
  if (fd >= 0) ::close(fd);
  if (!ok) throw EnvironmentError("--nproc: no free port on 127.0.0.1 for the ranks to meet");
  return ntohs(addr.sin_port);
}

// Rank 0 writes to this process's stderr; every other rank to `err` (read back at the end).
pid_t spawn(const std::vector<std::string>& args, const std::string& err) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (!err.empty() && !std::freopen(err.c_str(), "w", stderr)) ::_exit(127);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv("/proc/self/exe", argv.data());
    ::_exit(127);
  }
  if (pid < 0) throw EnvironmentError("--nproc: cannot start a rank (fork failed)");
  return pid;
}

struct Rank {
  pid_t pid = 0;
  std::string err;  ///< its stderr file (rank 0: none)
  int rc = -1;      ///< -1 while it runs
  bool stopped = false;  ///< ended by the launcher
};

// Reaps the ranks; after the first failure the others have kGraceSeconds to fail on their own (a
// lost peer is noticed at the next all-reduce, with a message) before they are stopped.
void wait_for(std::vector<Rank>& ranks) {
  constexpr int kGraceSeconds = 10;
  int failed_at = -1, ticks = 0;
  for (std::size_t left = ranks.size(); left > 0; ++ticks) {
    int status = 0;
    const pid_t done = ::waitpid(-1, &status, WNOHANG);
    if (done < 0) break;
    if (done == 0) {
      ::usleep(50000);
      if (failed_at >= 0 && ticks - failed_at == kGraceSeconds * 20)
        for (auto& r : ranks)
          if (r.rc < 0) r.stopped = ::kill(r.pid, SIGTERM) == 0;
      continue;
    }
    for (auto& r : ranks)
      if (r.pid == done) r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    for (const auto& r : ranks)
      if (r.pid == done && r.rc != 0 && failed_at < 0) failed_at = ticks;
    --left;
  }
}

std::string read_text(const std::string& file) {
  std::ifstream in(file);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

int launch_local_ranks(int nproc, const std::string& master) {
  if (nproc < 1 || nproc > 1024) throw InputError("--nproc: must be in [1, 1024]");
  const std::string where = master.empty() ? "127.0.0.1:" + std::to_string(free_loopback_port()) : master;
  std::vector<std::string> base = own_arguments_without_nproc();
  // Without --threads each rank would take one thread per core: N ranks share the cores instead.
  const bool threads_given = std::any_of(base.begin(), base.end(), [](const std::string& a) {
    return a == "--threads" || a.rfind("--threads=", 0) == 0;
  });
  if (!threads_given)
    for (const std::string& a : {std::string("--threads"), std::to_string(std::max(1, int(std::thread::hardware_concurrency()) / nproc))})
      base.push_back(a);
  const std::string tmp = std::filesystem::temp_directory_path() / ("trussseg-ranks-" + std::to_string(::getpid()));
  std::vector<Rank> ranks(static_cast<std::size_t>(nproc));
  for (int r = 0; r < nproc; ++r) {
    std::vector<std::string> args = base;
    for (const std::string& a : {std::string("--world-size"), std::to_string(nproc), std::string("--rank"),
                                 std::to_string(r), std::string("--master"), where})
      args.push_back(a);
    ranks[std::size_t(r)].err = r == 0 ? "" : tmp + "-" + std::to_string(r) + ".err";
    ranks[std::size_t(r)].pid = spawn(args, ranks[std::size_t(r)].err);
  }
  wait_for(ranks);
  // One message: rank 0's own when it failed by itself (already on stderr), else the first failed rank's.
  int code = 0;
  const Rank* shown = nullptr;
  if (ranks[0].rc != 0 && !ranks[0].stopped) code = ranks[0].rc;
  for (const auto& r : ranks)
    if (code == 0 && r.rc != 0 && !r.stopped) code = r.rc, shown = &r;
  for (const auto& r : ranks) {
    const std::string text = r.err.empty() ? "" : read_text(r.err);
    if (!r.err.empty()) std::filesystem::remove(r.err);
    if (&r == shown || (code == 0 && !text.empty())) std::fputs(text.c_str(), stderr);
  }
  return code != 0 ? code : ranks[0].rc;
}

}  // namespace trussseg::cli
