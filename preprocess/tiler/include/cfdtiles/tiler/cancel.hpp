#pragma once
// Cooperative cancellation: SIGINT/SIGTERM set a flag that the pipeline checks between
// chunks and regions; it then unwinds, the temporary dataset is removed, and the command
// exits 130. A second signal terminates at once (default action restored).
#include <stdexcept>

namespace cfdtiles::build {

struct Cancelled : std::runtime_error {
  Cancelled() : std::runtime_error("interrupted") {}
};

void install_cancel_handlers();
bool cancel_requested();
void request_cancel();  // what the handler does; also for tests
void reset_cancel();
inline void throw_if_cancelled() {
  if (cancel_requested()) throw Cancelled();
}

}  // namespace cfdtiles::build
