// parse_manifest on arbitrary text: a Manifest or an error message, never a crash; whatever
// is accepted must survive to_json -> parse_manifest unchanged in its serialised form.
#include <cstdlib>

#include "cfdtiles/manifest.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cfdtiles;
  std::string error;
  auto m = parse_manifest(std::string_view(reinterpret_cast<const char*>(data), size), error);
  if (!m) {
    if (error.empty()) std::abort();  // refusals must say why
    return 0;
  }
  for (const auto& r : m->regions) (void)m->region(r.id);
  for (const auto& q : m->quantities) (void)m->quantity_index(q.name);
  const std::string once = to_json(*m).dump();
  auto again = parse_manifest(once, error);
  if (!again || to_json(*again).dump() != once) std::abort();
  return 0;
}
