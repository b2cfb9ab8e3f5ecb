#include "process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace cfdtiles::faults {

std::filesystem::path bin(const std::string& name) { return std::filesystem::path(CFDTILES_BIN_DIR) / name; }

std::string read_text(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

Child::Child(const std::vector<std::string>& argv, const std::filesystem::path& log_prefix) : log_(log_prefix) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  const std::string out = log_.string() + ".out", err = log_.string() + ".err";
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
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
  const pid_t r = ::waitpid(pid_, &st, WNOHANG);
  if (r == 0) return true;
  status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return false;
}

int Child::wait(int timeout_ms) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (running()) {
    if (std::chrono::steady_clock::now() > end) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return status_;
}

void Child::kill(int sig) {
  if (running()) ::kill(pid_, sig);
}

std::string Child::out() const { return read_text(log_.string() + ".out"); }
std::string Child::err() const { return read_text(log_.string() + ".err"); }

int run(const std::vector<std::string>& argv, const std::filesystem::path& log_prefix, int timeout_ms) {
  Child c(argv, log_prefix);
  return c.wait(timeout_ms);
}

std::vector<std::string> build_argv(const std::filesystem::path& case_dir, const std::filesystem::path& out,
                                    const std::vector<std::string>& extra, int max_lod) {
  std::vector<std::string> a{bin("cfdtiles-preprocess").string(),
                             "build",
                             case_dir.string(),
                             out.string(),
                             "--region-size",
                             "25",
                             "--max-lod",
                             std::to_string(max_lod),
                             "--threads",
                             "2"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

}  // namespace cfdtiles::faults
