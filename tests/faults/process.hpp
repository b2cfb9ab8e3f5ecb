#pragma once
// Child processes for the fault tests: spawn a binary of CFDTILES_BIN_DIR with its output in
// files, wait with a deadline, kill it. Also: the synth + build commands the tests share.
#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace cfdtiles::faults {

std::filesystem::path bin(const std::string& name);  // CFDTILES_BIN_DIR/name

class Child {
 public:
  // argv[0] is a path; stdout and stderr go to log_prefix.out / .err.
  Child(const std::vector<std::string>& argv, const std::filesystem::path& log_prefix);
  ~Child();  // SIGKILL + reap if still running
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  pid_t pid() const { return pid_; }
  // Exit status, 128+signal when killed by one, -1 if still running after timeout_ms.
  int wait(int timeout_ms);
  bool running();
  void kill(int sig);
  std::string out() const;
  std::string err() const;

 private:
  pid_t pid_ = -1;
  int status_ = -1;
  std::filesystem::path log_;
};

// Runs to completion (killed after timeout_ms): exit status; output in log_prefix.*.
int run(const std::vector<std::string>& argv, const std::filesystem::path& log_prefix, int timeout_ms = 60000);

// cfdtiles-preprocess build CASE OUT with the arguments every fault test uses.
std::vector<std::string> build_argv(const std::filesystem::path& case_dir, const std::filesystem::path& out,
                                    const std::vector<std::string>& extra = {}, int max_lod = 3);

std::string read_text(const std::filesystem::path& p);

}  // namespace cfdtiles::faults
