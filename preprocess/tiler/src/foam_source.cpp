#include "cfdtiles/tiler/foam_source.hpp"

#include <algorithm>
#include <map>

namespace cfdtiles::build {
namespace fs = std::filesystem;
namespace {

// A piece's centre stream zipped with its quantities' streams of one time; without centres
// (the later times of a series) the values are read in chunks of the same size on their own.
class FoamPieceReader : public PieceReader {
 public:
  FoamPieceReader(const foam::Piece& piece, std::unique_ptr<foam::CentreStream> centres,
                  std::vector<std::unique_ptr<foam::FieldStream>> streams, std::vector<int> components, bool weights)
      : piece_(piece),
        centres_(std::move(centres)),
        streams_(std::move(streams)),
        components_(std::move(components)),
        weights_(weights) {}

  bool next(CellChunk& chunk, size_t max_cells) override {
    chunk.values.resize(streams_.size());
    chunk.weights.clear();
    const int64_t cells = piece_.mesh().n_cells;
    size_t n = 0;
    if (centres_) {
      if (centres_->next(chunk.centres, max_cells)) n = chunk.centres.size();
      if (weights_ && n > 0) {
        chunk.weights = centres_->volumes();
        if (chunk.weights.size() != n)
          throw foam::FoamError(piece_.root().string() + ": the centre stream gives no cell volumes");
      }
    } else {
      chunk.centres.clear();
      n = static_cast<size_t>(std::min<int64_t>(static_cast<int64_t>(max_cells), cells - done_));
    }
    if (n == 0) {
      chunk.centres.clear();
      for (size_t q = 0; q < streams_.size(); ++q) {
        // A field with more values than the mesh has cells is as broken as one with fewer.
        if (streams_[q]->next(chunk.values[q], max_cells))
          throw foam::FoamError(streams_[q]->info().file.string() + ": more values than the " +
                                std::to_string(cells) + " cells of " + piece_.root().string());
      }
      return false;
    }
    for (size_t q = 0; q < streams_.size(); ++q) {
      auto& v = chunk.values[q];
      const bool ok = streams_[q]->next(v, n);
      if (!ok || v.size() != n * static_cast<size_t>(components_[q]))
        throw foam::FoamError(streams_[q]->info().file.string() + ": field ends before cell " +
                              std::to_string(done_ + static_cast<int64_t>(n)) + " of the " + std::to_string(cells) +
                              " cells of " + piece_.root().string());
    }
    done_ += static_cast<int64_t>(n);
    return true;
  }

 private:
  const foam::Piece& piece_;
  std::unique_ptr<foam::CentreStream> centres_;  // null: values only
  std::vector<std::unique_ptr<foam::FieldStream>> streams_;
  std::vector<int> components_;
  bool weights_;
  int64_t done_ = 0;  // cells given so far
};

}  // namespace

FoamCellSource::FoamCellSource(const foam::Case& c, std::vector<std::string> times, foam::Quantities& quantities,
                               foam::CentreMethod centres, bool weights, fs::path temp_dir)
    : case_(c),
      times_(std::move(times)),
      q_(quantities),
      centres_(centres),
      weights_(weights && centres == foam::CentreMethod::openfoam),
      temp_dir_(std::move(temp_dir)) {
  if (times_.empty()) throw std::invalid_argument("FoamCellSource: no time to read");
  for (const auto& d : q_.defs()) quantities_.push_back(QuantitySpec{d.name, d.components, d.dimensions, d.units});
  cells_ = case_.mesh_totals().n_cells;
}

PreparedWork FoamCellSource::prepare_time(size_t time, uint64_t memory, unsigned threads, const fs::path& scratch,
                                          const std::function<void(int64_t, int64_t)>& progress,
                                          const PieceSelection& pieces) const {
  if (!q_.derives()) return {};
  scratch_ = temp_dir_.empty() ? scratch : temp_dir_;
  const PreparedWork work{static_cast<int64_t>(q_.prepare_pieces(pieces).size()), q_.prepare_work(pieces)};
  q_.prepare(
      times_.at(time), derive_options(memory, threads), [&](int64_t done) { progress(done, work.cells); }, pieces);
  return work;
}

foam::DeriveOptions FoamCellSource::derive_options(uint64_t memory, unsigned threads) const {
  foam::DeriveOptions opt;
  opt.memory_budget = memory;
  opt.threads = threads;
  opt.temp_dir = scratch_;
  opt.keep_geometry = times_.size() > 1;
  return opt;
}

std::unique_ptr<PieceReader> FoamCellSource::open_piece(size_t piece, uint64_t reader_memory,
                                                        unsigned reader_threads) const {
  foam::ReadOptions ro;
  ro.threads = reader_threads;
  ro.memory_budget = reader_memory;
  ro.temp_dir = temp_dir_;
  ro.centres = centres_;
  // With derived quantities their computation makes OpenFOAM's centres and volumes: they come
  // from it (the readers share the reader's memory).
  const foam::DeriveOptions opt = derive_options(reader_memory, reader_threads);
  auto centres = centres_ == foam::CentreMethod::openfoam ? q_.centres(piece, times_.front(), ro, opt)
                                                          : case_.piece(piece).centres(ro);
  return std::make_unique<FoamPieceReader>(case_.piece(piece), std::move(centres),
                                           streams(piece, times_.front(), opt), components(), weights_);
}

std::unique_ptr<PieceReader> FoamCellSource::open_values(size_t piece, size_t time, uint64_t reader_memory,
                                                         unsigned reader_threads) const {
  return std::make_unique<FoamPieceReader>(case_.piece(piece), nullptr,
                                           streams(piece, times_.at(time), derive_options(reader_memory, reader_threads)),
                                           components(), false);
}

std::vector<std::unique_ptr<foam::FieldStream>> FoamCellSource::streams(size_t piece, const std::string& time,
                                                                        const foam::DeriveOptions& opt) const {
  std::vector<std::unique_ptr<foam::FieldStream>> out;
  for (size_t q = 0; q < q_.defs().size(); ++q) out.push_back(q_.open(piece, time, q, opt));
  return out;
}

std::vector<int> FoamCellSource::components() const {
  std::vector<int> out;
  for (const auto& d : q_.defs()) out.push_back(d.components);
  return out;
}

FoamWallSource::FoamWallSource(const foam::Case& c) : case_(c) {
  for (size_t i = 0; i < c.piece_count(); ++i)
    for (const auto& p : c.piece(i).mesh().patches)
      if (p.type == "wall" && std::find(names_.begin(), names_.end(), p.name) == names_.end()) names_.push_back(p.name);
}

void FoamWallSource::for_each_face(const std::function<void(size_t, std::span<const glm::dvec3>)>& face) const {
  std::vector<glm::dvec3> points;
  for (size_t i = 0; i < case_.piece_count(); ++i) {
    const foam::Piece& piece = case_.piece(i);
    const auto& patches = piece.mesh().patches;
    std::vector<size_t> selected;
    std::map<size_t, size_t> to_name;  // piece patch index -> index in names_
    for (size_t p = 0; p < patches.size(); ++p) {
      if (patches[p].type != "wall") continue;
      selected.push_back(p);
      to_name[p] = static_cast<size_t>(std::find(names_.begin(), names_.end(), patches[p].name) - names_.begin());
    }
    if (selected.empty()) continue;
    auto stream = piece.patch_faces(selected);
    size_t patch = 0;
    while (stream->next(points, patch)) face(to_name.at(patch), points);
  }
}

SourceInfo describe_source(const foam::Case& c, const std::vector<std::string>& times,
                           const std::vector<std::string>& fields, bool point_bounds) {
  SourceInfo info;
  info.path = fs::absolute(c.dir()).lexically_normal().string();
  info.times = times;
  info.decomposed = c.decomposed();
  for (size_t i = 0; i < c.piece_count(); ++i) {
    const foam::Piece& piece = c.piece(i);
    info.mesh_bytes += foam::stored_bytes(piece.root() / "constant" / "polyMesh");
    for (const auto& time : times)
      for (const auto& f : piece.fields(time)) {
        if (std::find(fields.begin(), fields.end(), f.name) == fields.end())
          continue;
        info.input_bytes += foam::stored_bytes(f.file);
      }
  }
  info.input_bytes += info.mesh_bytes;
  if (!point_bounds) return info;
  const foam::Bounds b = c.point_bounds();
  if (b.empty()) throw std::runtime_error(c.dir().string() + ": the mesh has no points");
  info.point_bounds = Box{b.min, b.max};
  return info;
}

}  // namespace cfdtiles::build
