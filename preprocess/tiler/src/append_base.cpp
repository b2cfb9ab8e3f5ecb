#include "cfdtiles/tiler/append_base.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <stdexcept>
#include <string>

#include "cfdtiles/tiler/cancel.hpp"
#include "cfdtiles/tiler/scratch_file.hpp"
#include "cfdtiles/fd_io.hpp"

namespace cfdtiles::build {
namespace fs = std::filesystem;
namespace {

constexpr size_t kCopyBlock = size_t{64} << 20;

// An entry the manifest does not describe (the server would refuse the dataset), or empty.
std::string foreign_entry(const IndexEntry& e, const Manifest& m) {
  if (e.quantity >= m.quantities.size()) return "quantity " + std::to_string(e.quantity) + " not in manifest.json";
  if (static_cast<uint8_t>(m.quantities[e.quantity].encoding) != e.encoding)
    return "encoding " + std::to_string(e.encoding) + " differs from manifest.json's";
  if (e.lod > m.max_lod) return "lod " + std::to_string(e.lod) + " > max_lod";
  if (e.time >= m.times.size()) return "time " + std::to_string(e.time) + " not in manifest.json";
  if (!m.region(e.region)) return "region " + std::to_string(e.region) + " not in manifest.json";
  return {};
}

}  // namespace

Manifest read_dataset_manifest(const fs::path& dir) {
  std::string error;
  auto m = read_manifest_file((dir / "manifest.json").string(), error);
  if (!m) throw std::runtime_error("cannot extend " + dir.string() + ": " + error);
  return std::move(*m);
}

void copy_dataset_files(const fs::path& from, const Manifest& base, const fs::path& to, Progress& progress) {
  const fs::path src = from / "tiles.pack", dst = to / "tiles.pack";
  const int in_fd = ::open(src.c_str(), O_RDONLY | O_CLOEXEC);
  if (in_fd < 0) throw_file_error(errno, "cannot open", src);
  const int out_fd = ::open(dst.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (out_fd < 0) {
    const int err = errno;
    ::close(in_fd);
    throw_file_error(err, "cannot create", dst);
  }
  struct Closer {
    int a, b;
    ~Closer() {
      ::close(a);
      ::close(b);
    }
  } closer{in_fd, out_fd};
  struct stat st {};
  if (::fstat(in_fd, &st) != 0) throw_file_error(errno, "cannot stat", src);
  const auto size = static_cast<uint64_t>(st.st_size);
  if (size != base.pack_bytes)
    throw std::runtime_error(src.string() + ": " + std::to_string(size) + " bytes, manifest.json says " +
                             std::to_string(base.pack_bytes));
  progress.begin("copy tiles", size, "B");
  uint64_t done = 0;
  while (done < size) {
    throw_if_cancelled();
    const fd_io::IoResult r = fd_io::copy_some(in_fd, out_fd, std::min<uint64_t>(kCopyBlock, size - done));
    if (!r.ok()) throw_file_error(r.error, "cannot copy into", dst);
    if (r.bytes == 0) throw std::runtime_error(src.string() + ": ended after " + std::to_string(done) + " bytes");
    done += r.bytes;
    progress.update(done);
  }
  progress.end();
  for (const GeometryFile& g : base.geometry) {
    std::error_code ec;
    fs::create_hard_link(from / g.file, to / g.file, ec);  // never written in place, so sharing is safe
    if (ec) fs::copy_file(from / g.file, to / g.file, fs::copy_options::overwrite_existing);
  }
}

void check_append_base(const Manifest& base, const CellSource& cells, const BuildOptions& o) {
  auto refuse = [&](const std::string& what) {
    throw std::invalid_argument("--append to " + o.out.string() + ": " + what);
  };
  if (base.max_lod != o.max_lod) refuse("the dataset has max_lod " + std::to_string(base.max_lod));
  if (base.halo != o.halo) refuse("the dataset has halo " + std::to_string(base.halo));
  const auto& qs = cells.quantities();
  if (base.quantities.size() != qs.size() + 1) refuse("the dataset has other quantities");
  for (size_t q = 0; q < qs.size(); ++q) {
    const Quantity& bq = base.quantities[q];
    if (bq.name != qs[q].name || bq.components != qs[q].components)
      refuse("quantity " + std::to_string(q) + " of the dataset is " + bq.name + ", the source's " + qs[q].name);
    if (bq.encoding != o.encoding || bq.shuffle != o.shuffle)
      refuse("quantity " + bq.name + " is stored as " + std::string(encoding_name(bq.encoding)) +
             (bq.shuffle ? " shuffled" : ""));
  }
  if (base.source_cells != cells.cell_count())
    refuse("the dataset was built from " + std::to_string(base.source_cells) + " cells, the case has " +
           std::to_string(cells.cell_count()) + " (--append needs the same mesh)");
}

void take_over_dataset(const fs::path& out, const Manifest& base, const fs::path& temp, Progress& progress) {
  const Manifest now = read_dataset_manifest(out);
  if (now.times != base.times || now.pack_bytes != base.pack_bytes)
    throw std::runtime_error(out.string() + " changed while this build started (another build replaced it); run "
                                            "--append again");
  copy_dataset_files(out, base, temp, progress);
}

uint64_t extended_input_bytes(const Manifest* base, const SourceInfo& info) {
  if (!base) return info.input_bytes;
  // The extended dataset's own input plus the new times' fields (the mesh is the same).
  return base->input_bytes + (info.input_bytes - std::min(info.input_bytes, info.mesh_bytes));
}

void keep_entries(const fs::path& from, const Manifest& base, PackWriter& pack) {
  const std::string idx = (from / "tiles.idx").string();
  uint64_t count = 0;
  std::string error;
  const bool ok = PackReader::scan(from, error, [&](const IndexEntry& e) {
    if (std::string why = foreign_entry(e, base); !why.empty())
      throw std::runtime_error(idx + ": entry " + std::to_string(count) + ": " + why);
    pack.keep(e);
    ++count;
  });
  if (!ok) throw std::runtime_error("cannot extend " + from.string() + ": " + error);
  if (count != base.index_entries)
    throw std::runtime_error(idx + ": " + std::to_string(count) + " entries, manifest.json says " +
                             std::to_string(base.index_entries));
}

}  // namespace cfdtiles::build
