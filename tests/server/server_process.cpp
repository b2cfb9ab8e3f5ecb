#include "server_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace cfdtiles::test {

namespace {

std::filesystem::path temp_file(const char* tag) {
  static std::atomic<int> n{0};
  return std::filesystem::temp_directory_path() /
         ("cfdtiles-serve-" + std::string(tag) + "-" + std::to_string(::getpid()) + "-" + std::to_string(n++));
}

// Spawns the binary with stdout to a pipe (read end returned) and stderr to `err`.
pid_t spawn(const std::vector<std::string>& args, const std::filesystem::path& err, int& stdout_fd) {
  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, pipe_fds[1], 1);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  std::vector<std::string> full = {serve_binary().string()};
  full.insert(full.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : full) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  ::close(pipe_fds[1]);
  if (rc != 0) {
    ::close(pipe_fds[0]);
    throw std::runtime_error("cannot start " + full[0]);
  }
  stdout_fd = pipe_fds[0];
  return pid;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// waitpid with a deadline; the status decoded as in ServerProcess::stop.
int wait_for(pid_t pid, int timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (true) {
    int st = 0;
    const pid_t r = ::waitpid(pid, &st, WNOHANG);
    if (r == pid) return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    if (std::chrono::steady_clock::now() >= deadline) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

}  // namespace

std::filesystem::path serve_binary() { return std::filesystem::path(CFDTILES_BIN_DIR) / "cfdtiles-serve"; }

ServerProcess::ServerProcess(const std::vector<std::string>& args) {
  stderr_path_ = temp_file("stderr");
  std::vector<std::string> full = {"--port", "0"};
  full.insert(full.end(), args.begin(), args.end());
  pid_ = spawn(full, stderr_path_, stdout_fd_);
  std::string out;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  constexpr std::string_view kPrefix = "listening on http://";
  while (std::chrono::steady_clock::now() < deadline) {
    pollfd p{stdout_fd_, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    char buf[256];
    const ssize_t n = ::read(stdout_fd_, buf, sizeof buf);
    if (n <= 0) break;
    out.append(buf, static_cast<size_t>(n));
    const size_t at = out.find(kPrefix);
    const size_t nl = at == std::string::npos ? at : out.find('\n', at);
    if (nl != std::string::npos) {
      const std::string url = out.substr(at + kPrefix.size(), nl - at - kPrefix.size());
      const size_t colon = url.rfind(':');
      port_ = static_cast<uint16_t>(std::stoi(url.substr(colon + 1)));
      return;
    }
  }
  stop(SIGKILL, 2000);
  throw std::runtime_error("cfdtiles-serve did not start: stdout '" + out + "' stderr '" + stderr_text() + "'");
}

ServerProcess::~ServerProcess() {
  if (pid_ > 0) stop(SIGKILL, 5000);
  if (stdout_fd_ >= 0) ::close(stdout_fd_);
  std::error_code ec;
  std::filesystem::remove(stderr_path_, ec);
}

int ServerProcess::stop(int sig, int timeout_ms) {
  if (pid_ <= 0) return -1;
  ::kill(pid_, sig);
  int st = wait_for(pid_, timeout_ms);
  if (st == -1) {
    ::kill(pid_, SIGKILL);
    wait_for(pid_, 5000);
  }
  pid_ = -1;
  return st;
}

std::string ServerProcess::stderr_text() const { return slurp(stderr_path_); }

RunResult run_serve(const std::vector<std::string>& args, int timeout_ms) {
  RunResult r;
  const auto err = temp_file("run");
  int out_fd = -1;
  const pid_t pid = spawn(args, err, out_fd);
  r.status = wait_for(pid, timeout_ms);
  if (r.status == -1) {
    ::kill(pid, SIGKILL);
    wait_for(pid, 5000);
  }
  char buf[4096];
  ssize_t n;
  while ((n = ::read(out_fd, buf, sizeof buf)) > 0) r.stdout_text.append(buf, static_cast<size_t>(n));
  ::close(out_fd);
  r.stderr_text = slurp(err);
  std::error_code ec;
  std::filesystem::remove(err, ec);
  return r;
}

}  // namespace cfdtiles::test
