#include "server_process.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

namespace cfdtiles::test {

namespace {

std::filesystem::path temp_prefix(const char* tag) {
  static std::atomic<int> n{0};
  return std::filesystem::temp_directory_path() /
         ("cfdtiles-serve-" + std::string(tag) + "-" + std::to_string(::getpid()) + "-" + std::to_string(n++));
}

void remove_logs(const std::filesystem::path& prefix) {
  std::error_code ec;
  std::filesystem::remove(prefix.string() + ".out", ec);
  std::filesystem::remove(prefix.string() + ".err", ec);
}

}  // namespace

std::filesystem::path serve_binary() { return cfdtiles::testing::bin("cfdtiles-serve"); }

ServerProcess::ServerProcess(const std::vector<std::string>& args) : log_(temp_prefix("server")) {
  std::vector<std::string> full = {serve_binary().string(), "--port", "0"};
  full.insert(full.end(), args.begin(), args.end());
  child_ = std::make_unique<cfdtiles::testing::Child>(full, log_);
  std::string out;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  constexpr std::string_view kPrefix = "listening on http://";
  while (std::chrono::steady_clock::now() < deadline) {
    const bool exited = !child_->running();
    out = child_->out();
    const size_t at = out.find(kPrefix);
    const size_t nl = at == std::string::npos ? at : out.find('\n', at);
    if (nl != std::string::npos) {
      const std::string url = out.substr(at + kPrefix.size(), nl - at - kPrefix.size());
      const size_t colon = url.rfind(':');
      port_ = static_cast<uint16_t>(std::stoi(url.substr(colon + 1)));
      return;
    }
    if (exited) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const std::string err = stderr_text();
  stop(SIGKILL, 2000);
  remove_logs(log_);
  throw std::runtime_error("cfdtiles-serve did not start: stdout '" + out + "' stderr '" + err + "'");
}

ServerProcess::~ServerProcess() {
  stop(SIGKILL, 5000);
  child_.reset();
  remove_logs(log_);
}

int ServerProcess::stop(int sig, int timeout_ms) {
  if (stopped_ || !child_) return -1;
  stopped_ = true;
  child_->kill(sig);
  const int st = child_->wait(timeout_ms);
  if (st == -1) {
    child_->kill(SIGKILL);
    child_->wait(5000);
  }
  return st;
}

std::string ServerProcess::stderr_text() const { return child_->err(); }

RunResult run_serve(const std::vector<std::string>& args, int timeout_ms) {
  std::vector<std::string> full = {serve_binary().string()};
  full.insert(full.end(), args.begin(), args.end());
  cfdtiles::testing::RunOptions o;
  o.timeout_ms = timeout_ms;
  const cfdtiles::testing::Outcome out = cfdtiles::testing::run(full, o);
  RunResult r;
  r.status = out.status;
  r.stderr_text = out.err;
  r.stdout_text = out.out;
  return r;
}

}  // namespace cfdtiles::test
