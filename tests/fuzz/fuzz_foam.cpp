// The OpenFOAM reader's parsers on arbitrary file contents. The first byte picks the entry
// point (header + dictionary, label/scalar/vector list, faces, boundary, volField, a collated
// container's blocks read as a volField); the rest is the file. Every problem must surface as FoamError (any other exception escapes and
// libFuzzer reports it), never a crash, hang or unbounded allocation.
#include "cfdtiles/foam/case.hpp"
#include "collated.hpp"
#include "dict.hpp"
#include "fields.hpp"
#include "fuzz_util.hpp"
#include "lists.hpp"
#include "mesh_files.hpp"
#include "scanner.hpp"

namespace {

using namespace cfdtiles::foam;

// Reads in bounded chunks so a huge declared count costs the reader, not this harness.
void drain_list(ListReader& l, Elem e) {
  constexpr int64_t kChunk = 4096;
  std::vector<int64_t> labels(kChunk);
  std::vector<double> scalars(kChunk * 3);
  while (l.remaining() > 0) {
    const auto n = static_cast<size_t>(std::min(kChunk, l.remaining()));
    if (e == Elem::label)
      l.read_labels(labels.data(), n, -1000000, 1000000);
    else
      l.read_scalars(scalars.data(), n);
  }
  l.finish();
}

void run(int mode, const std::filesystem::path& file) {
  switch (mode) {
    case 0: {
      Scanner sc(file, 256);  // small chunks: refills inside tokens
      (void)read_header(sc);
      Dict d;
      (void)parse_entries(sc, d);
      break;
    }
    case 1:
    case 2:
    case 3: {
      const Elem e = mode == 1 ? Elem::label : mode == 2 ? Elem::scalar : Elem::vector;
      ListFile f(file, e, {"labelList", "scalarField", "vectorField"}, "fuzz list");
      drain_list(f.list(), e);
      break;
    }
    case 4: {
      FaceReader r(file, 1000);
      std::vector<int64_t> offsets, labels;
      while (r.next(512, offsets, labels) > 0) {
      }
      break;
    }
    case 5:
      (void)read_boundary(file);
      break;
    case 7: {
      // The file as processors2/0/U; processor 1's block, then processor 0's, as fields.
      const auto dir = file.parent_path() / "processors2";
      std::filesystem::create_directories(dir / "0");
      std::filesystem::rename(file, dir / "0" / "U");
      forget_block_indexes(dir);  // the same path every run: no index of the previous input
      for (const char* k : {"processor1", "processor0"}) {
        const auto piece_file = dir / k / "0" / "U";
        (void)read_field_info(piece_file);
        auto s = open_field(piece_file, 64);
        std::vector<double> out;
        while (s->next(out, 16)) {
        }
      }
      break;
    }
    default: {
      (void)read_field_info(file);
      auto s = open_field(file, 64);
      std::vector<double> out;
      while (s->next(out, 16)) {
      }
      break;
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  cfdtiles::foam::set_warning_handler([](const std::string&) {});  // warnings are expected, not findings
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  cfdtiles::fuzz::Bytes in(data, size);
  const int mode = in.take<uint8_t>() % 8;
  const auto file = cfdtiles::fuzz::scratch_dir() / "foamfile";
  cfdtiles::fuzz::write_bytes(file, in.rest());
  try {
    run(mode, file);
  } catch (const FoamError&) {
  }
  return 0;
}
