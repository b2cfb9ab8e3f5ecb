#include "subprocess.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace cfdtiles::testing {

std::filesystem::path bin(const std::string& name) { return std::filesystem::path(CFDTILES_BIN_DIR) / name; }

std::string read_text(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

Child::Child(std::vector<std::string> argv, const std::filesystem::path& log_prefix,
             const std::filesystem::path& stdin_file)
    : log_(log_prefix) {
  if (argv.empty()) throw std::invalid_argument("Child: no program");
  if (argv[0].find('/') == std::string::npos) argv[0] = bin(argv[0]).string();
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  const std::string out = log_.string() + ".out", err = log_.string() + ".err";
  posix_spawn_file_actions_addopen(&fa, 0, stdin_file.c_str(), O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> args;
  for (auto& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  const int rc = posix_spawn(&pid_, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("cannot spawn " + argv[0]);
}

Child::~Child() {
  if (running()) {
    kill(SIGKILL);
    wait(10000);
  }
}

bool Child::running() {
  if (status_ >= 0 || pid_ < 0) return false;
  int st = 0;
  struct rusage ru {};
  const pid_t r = ::wait4(pid_, &st, WNOHANG, &ru);
  if (r == 0) return true;
  status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  peak_rss_ = ru.ru_maxrss * 1024L;
  return false;
}

int Child::wait(int timeout_ms) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (running()) {
    if (std::chrono::steady_clock::now() > end) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return status_;
}

void Child::kill(int sig) {
  if (running()) ::kill(pid_, sig);
}

std::string Child::out() const { return read_text(log_.string() + ".out"); }
std::string Child::err() const { return read_text(log_.string() + ".err"); }

Outcome run(std::vector<std::string> argv, const RunOptions& options) {
  static std::atomic<int> counter{0};
  const bool private_logs = options.log_prefix.empty();
  const std::filesystem::path log =
      private_logs ? std::filesystem::temp_directory_path() /
                         ("cfdtiles-run-" + std::to_string(::getpid()) + "-" + std::to_string(counter++))
                   : options.log_prefix;
  Outcome r;
  {
    Child c(std::move(argv), log, options.stdin_file);
    if (options.on_start) options.on_start(c.pid());
    r.status = c.wait(options.timeout_ms);
    if (r.status < 0) c.kill(SIGKILL);
    r.out = c.out();
    r.err = c.err();
    r.peak_rss = c.peak_rss();
  }
  if (private_logs) {
    std::error_code ec;
    std::filesystem::remove(log.string() + ".out", ec);
    std::filesystem::remove(log.string() + ".err", ec);
  }
  return r;
}

Outcome run_shell(const std::string& command, const RunOptions& options) {
  return run({"/bin/sh", "-c", command}, options);
}

Outcome run_in_child(const std::function<int()>& body) {
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("cannot fork");
  if (pid == 0) ::_exit(body());
  int status = 0;
  struct rusage ru {};
  while (::wait4(pid, &status, 0, &ru) < 0 && errno == EINTR) {
  }
  Outcome r;
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.peak_rss = ru.ru_maxrss * 1024L;
  return r;
}

}  // namespace cfdtiles::testing
