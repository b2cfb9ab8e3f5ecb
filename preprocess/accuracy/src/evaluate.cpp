// The accuracy evaluation (see evaluate.hpp). Pass 1 streams the fields only, for their
// ranges (NRMSE, histogram scale, relative-error threshold); pass 2 streams centres and
// fields together and samples every LoD of every dataset at each centre.
#include "cfdtiles/accuracy/evaluate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include "cfdtiles/accuracy/sampler.hpp"
#include "cfdtiles/accuracy/tile_cache.hpp"
#include "cfdtiles/foam/quantities.hpp"
#include "cfdtiles/manifest.hpp"
#include "cfdtiles/pack.hpp"

namespace cfdtiles::accuracy {
namespace {

struct CaseField {
  std::string name;
  int components = 1;
  std::vector<double> min, max;  // per component, then magnitude (vectors)
  int64_t invalid = 0;
};

bool all_finite(const double* v, int n) {
  for (int c = 0; c < n; ++c)
    if (!std::isfinite(v[c])) return false;
  return true;
}

double norm(const double* v, int n) {
  double s = 0;
  for (int c = 0; c < n; ++c) s += v[c] * v[c];
  return std::sqrt(s);
}

// Pass 1: ranges and invalid counts of the fields, all pieces.
void scan_fields(const foam::Case& cs, const foam::Quantities& qs, const std::string& time,
                 std::vector<CaseField>& fields, size_t chunk) {
  std::vector<double> buf;
  for (size_t fi = 0; fi < fields.size(); ++fi) {
    CaseField& f = fields[fi];
    const size_t slots = f.components + (f.components > 1 ? 1 : 0);
    f.min.assign(slots, std::numeric_limits<double>::infinity());
    f.max.assign(slots, -std::numeric_limits<double>::infinity());
    for (size_t i = 0; i < cs.piece_count(); ++i) {
      auto stream = qs.open(i, time, fi);
      while (stream->next(buf, chunk)) {
        for (size_t k = 0; k + f.components <= buf.size(); k += f.components) {
          const double* v = &buf[k];
          if (!all_finite(v, f.components)) {
            ++f.invalid;
            continue;
          }
          for (int c = 0; c < f.components; ++c) {
            f.min[c] = std::min(f.min[c], v[c]);
            f.max[c] = std::max(f.max[c], v[c]);
          }
          if (f.components > 1) {
            const double m = norm(v, f.components);
            f.min.back() = std::min(f.min.back(), m);
            f.max.back() = std::max(f.max.back(), m);
          }
        }
      }
    }
    for (size_t s = 0; s < slots; ++s)
      if (f.min[s] > f.max[s]) f.min[s] = f.max[s] = 0;  // no finite value at all
  }
}

using LodStats = std::array<std::array<ErrorStats, 3>, kMethods>;

struct DatasetState {
  struct Q {
    uint16_t index = 0;  // position in the manifest's quantities
    size_t field = 0;    // position in the case field list
    int components = 1;
    size_t metric = 0;  // first metric of this quantity (vectors have two)
  };
  DatasetReport rep;
  Manifest manifest;
  std::optional<PackReader> pack;
  std::unique_ptr<TileCache> cache;
  uint32_t time_index = 0;
  int flags_index = -1;  // position of `_flags` in the manifest's quantities; -1: none
  std::vector<Q> qs;
  std::vector<std::vector<LodStats>> stats;  // [metric][lod]
};

std::unique_ptr<DatasetState> open_dataset(const std::filesystem::path& dir, uint64_t cache_bytes) {
  auto ds = std::make_unique<DatasetState>();
  std::string err;
  auto m = read_manifest_file((dir / "manifest.json").string(), err);
  if (!m) throw std::runtime_error((dir / "manifest.json").string() + ": " + err);
  ds->manifest = std::move(*m);
  ds->pack = PackReader::open(dir, err);
  if (!ds->pack) throw std::runtime_error(dir.string() + ": " + err);
  ds->cache = std::make_unique<TileCache>(*ds->pack, ds->manifest, cache_bytes);
  ds->rep.dir = dir;
  return ds;
}

// Byte counts per quantity and LoD, from the index.
void count_bytes(DatasetState& ds) {
  const Manifest& m = ds.manifest;
  for (const auto& q : m.quantities) {
    QuantityReport qr;
    qr.name = q.name;
    qr.encoding = std::string(encoding_name(q.encoding));
    qr.components = q.components;
    qr.lods.resize(m.max_lod + 1);
    ds.rep.quantities.push_back(std::move(qr));
  }
  for (const IndexEntry& e : ds.pack->entries()) {
    if (e.time != ds.time_index || e.quantity >= ds.rep.quantities.size() || e.lod > m.max_lod) continue;
    QuantityReport& qr = ds.rep.quantities[e.quantity];
    LodBytes& b = qr.lods[e.lod];
    ++b.tiles;
    b.stored += e.stored_size;
    b.raw += e.raw_size;
    b.voxels += static_cast<uint64_t>(tile_voxels(e.lod, m.halo)) * qr.components;
  }
}

void classify_regions(DatasetState& ds) {
  std::vector<int64_t> cells;
  for (const auto& r : ds.manifest.regions) cells.push_back(r.cells);
  if (cells.empty()) return;
  auto mid = cells.begin() + static_cast<std::ptrdiff_t>(cells.size() / 2);
  std::nth_element(cells.begin(), mid, cells.end());
  ds.rep.median_cells = *mid;
  for (const auto& r : ds.manifest.regions) {
    const bool dense = r.cells >= ds.rep.median_cells;
    (dense ? ds.rep.dense_regions : ds.rep.sparse_regions) += 1;
    (dense ? ds.rep.dense_cells : ds.rep.sparse_cells) += r.cells;
  }
}

// Maps the dataset's quantities onto case quantities (adding new ones) and sets up the metrics;
// check_quantities() then resolves them on the case.
void bind_quantities(DatasetState& ds, std::vector<CaseField>& fields) {
  const Manifest& m = ds.manifest;
  for (size_t qi = 0; qi < m.quantities.size(); ++qi) {
    const Quantity& q = m.quantities[qi];
    if (q.kind == "flags") {
      ds.flags_index = static_cast<int>(qi);
      continue;
    }
    auto f = std::find_if(fields.begin(), fields.end(), [&](const CaseField& c) { return c.name == q.name; });
    if (f == fields.end()) {
      fields.push_back(CaseField{q.name, q.components, {}, {}, 0});
      f = fields.end() - 1;
    }
    DatasetState::Q bound;
    bound.index = static_cast<uint16_t>(qi);
    bound.field = static_cast<size_t>(f - fields.begin());
    bound.components = q.components;
    bound.metric = ds.rep.metrics.size();
    ds.qs.push_back(bound);
    if (q.components == 1) {
      ds.rep.metrics.push_back(Metric{q.name, q.name, "scalar"});
    } else {
      ds.rep.metrics.push_back(Metric{"|" + q.name + "|", q.name, "magnitude"});
      ds.rep.metrics.push_back(Metric{q.name, q.name, "vector"});
    }
  }
}

// The case's quantities of the same names (fields, their components, or derived on the mesh as
// the build derived them: the dataset's gradient scheme), which must have the dataset's shape.
std::unique_ptr<foam::Quantities> case_quantities(const foam::Case& cs, const std::string& time,
                                                  const std::vector<CaseField>& fields, const DatasetState& first) {
  std::vector<std::string> names;
  for (const CaseField& f : fields) names.push_back(f.name);
  foam::QuantityOptions qo;
  const auto& build = first.manifest.build;
  const nlohmann::json opts = build.is_object() ? build.value("options", nlohmann::json::object()) : nlohmann::json::object();
  if (opts.is_object() && opts.contains("grad_scheme") && opts["grad_scheme"].is_string())
    qo.grad_scheme = opts["grad_scheme"].get<std::string>();
  std::unique_ptr<foam::Quantities> q;
  try {
    q = std::make_unique<foam::Quantities>(cs, time, names, qo);
  } catch (const foam::FoamError& e) {
    throw std::runtime_error(first.rep.dir.string() + ": " + e.what());
  }
  for (size_t i = 0; i < fields.size(); ++i)
    if (q->defs()[i].components != fields[i].components)
      throw std::runtime_error("quantity '" + fields[i].name + "' has " + std::to_string(fields[i].components) +
                               " components in the dataset, " + std::to_string(q->defs()[i].components) +
                               " in the case at time " + time);
  return q;
}

// Ranges known: set them on the metrics and create the accumulators.
void init_stats(DatasetState& ds, const std::vector<CaseField>& fields, double rel_eps) {
  for (const auto& q : ds.qs) {
    const CaseField& f = fields[q.field];
    const size_t n_metrics = q.components == 1 ? 1 : 2;
    for (size_t k = 0; k < n_metrics; ++k) {
      Metric& mt = ds.rep.metrics[q.metric + k];
      mt.min = f.min.back();  // scalar: its only slot; vector: magnitude
      mt.max = f.max.back();
    }
  }
  ds.stats.clear();
  for (const Metric& mt : ds.rep.metrics) {
    const double range = mt.range();
    const double big = std::max(std::fabs(mt.min), std::fabs(mt.max));
    const double scale = range > 0 ? range : (big > 0 ? big : 1.0);
    ErrorStats proto(scale, rel_eps * range);
    LodStats lod_stats;
    for (auto& per_method : lod_stats) per_method.fill(proto);
    ds.stats.emplace_back(ds.manifest.max_lod + 1, lod_stats);
  }
}

// One field's values in step with the centre chunks. The reader may hand out chunks of any
// size up to the maximum (case.hpp), and centres and fields need not agree, so values are
// buffered until they cover the centres of the chunk.
class AlignedField {
 public:
  AlignedField(std::unique_ptr<foam::FieldStream> s, int components) : stream_(std::move(s)), comps_(components) {}
  // The values of the next `cells` cells (valid until the next call); nullptr when the field
  // ends first.
  const double* take(size_t cells, size_t chunk) {
    const size_t need = cells * static_cast<size_t>(comps_);
    if (buf_.size() - pos_ < need) {
      buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(pos_));
      pos_ = 0;
    }
    while (buf_.size() - pos_ < need) {
      if (!stream_->next(tmp_, chunk)) return nullptr;
      buf_.insert(buf_.end(), tmp_.begin(), tmp_.end());
    }
    const double* p = buf_.data() + pos_;
    pos_ += need;
    return p;
  }
  // True when no value is left (the field has no more cells than the mesh).
  bool at_end(size_t chunk) {
    if (pos_ < buf_.size()) return false;
    while (stream_->next(tmp_, chunk))
      if (!tmp_.empty()) return false;
    return true;
  }

 private:
  std::unique_ptr<foam::FieldStream> stream_;
  int comps_;
  std::vector<double> buf_, tmp_;
  size_t pos_ = 0;
};

struct CellSamples {
  std::array<std::vector<double>, kMethods> by_method;
};

DecodedTile fetch_tile(DatasetState& ds, int64_t r, uint16_t quantity, int lod, size_t values) {
  const TileKey key{ds.time_index, static_cast<uint32_t>(r), quantity, static_cast<uint8_t>(lod)};
  DecodedTile tile = ds.cache->get(key);
  if (!tile || tile->size() != values)
    throw std::runtime_error(ds.rep.dir.string() + ": region " + std::to_string(r) + " quantity '" +
                             ds.manifest.quantities[quantity].name + "' LoD " + std::to_string(lod) +
                             (tile ? " tile has the wrong size" : " has no tile"));
  return tile;
}

// Pass 2 work for one cell of one dataset.
void compare_cell(DatasetState& ds, const glm::dvec3& p, const std::vector<const double*>& field_values, size_t k,
                  CellSamples& tmp) {
  const Manifest& m = ds.manifest;
  const RegionGrid& grid = m.grid;
  const Box& area = grid.bounds;
  if (p.x < area.min.x || p.y < area.min.y || p.z < area.min.z || p.x > area.max.x || p.y > area.max.y ||
      p.z > area.max.z) {
    ++ds.rep.cells_outside_bounds;  // dropped by a `build --bounds` smaller than the mesh
    return;
  }
  const int64_t r = grid.region_of(p);
  const Region* reg = m.region(r);
  if (!reg) {
    ++ds.rep.cells_without_tiles;
    return;
  }
  const int cls = reg->cells >= ds.rep.median_cells ? kDense : kSparse;
  const Box box = grid.region_box(r);
  for (int lod = 0; lod <= m.max_lod; ++lod) {
    const TileGeometry one{lod, m.halo, 1};
    const SamplePoint sp = locate_sample(grid, box, r, one, p);
    DecodedTile flags;  // shared by the quantities of this LoD
    if (ds.flags_index >= 0) flags = fetch_tile(ds, r, static_cast<uint16_t>(ds.flags_index), lod, one.values());
    for (const auto& q : ds.qs) {
      const double* orig = field_values[q.field] + k * static_cast<size_t>(q.components);
      if (!all_finite(orig, q.components)) continue;  // the build skipped or refused it; counted in pass 1
      const TileGeometry g{lod, m.halo, q.components};
      DecodedTile tile = fetch_tile(ds, r, q.index, lod, g.values());
      for (auto& v : tmp.by_method) v.resize(q.components);
      sample_nearest(*tile, g, sp, tmp.by_method[kNearest]);
      sample_trilinear(*tile, g, sp, tmp.by_method[kTrilinearPlain]);
      if (flags)
        sample_trilinear_measured(*tile, *flags, g, sp, tmp.by_method[kTrilinear]);
      else
        tmp.by_method[kTrilinear] = tmp.by_method[kTrilinearPlain];
      for (int method = 0; method < kMethods; ++method) {
        const double* s = tmp.by_method[method].data();
        LodStats& first = ds.stats[q.metric][lod];
        if (q.components == 1) {
          first[method][kAll].add(s[0], orig[0]);
          first[method][cls].add(s[0], orig[0]);
          continue;
        }
        const double mag_new = norm(s, q.components), mag_old = norm(orig, q.components);
        first[method][kAll].add(mag_new, mag_old);
        first[method][cls].add(mag_new, mag_old);
        double diff[3] = {0, 0, 0};
        for (int c = 0; c < q.components && c < 3; ++c) diff[c] = s[c] - orig[c];
        const double err = norm(diff, std::min(q.components, 3));
        LodStats& vec = ds.stats[q.metric + 1][lod];
        vec[method][kAll].add_error(err, mag_old);
        vec[method][cls].add_error(err, mag_old);
      }
    }
  }
}

}  // namespace

Report evaluate(const std::filesystem::path& case_dir, const std::vector<std::filesystem::path>& dataset_dirs,
                const Options& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  if (dataset_dirs.empty()) throw std::invalid_argument("no dataset given");
  std::vector<std::unique_ptr<DatasetState>> datasets;
  // The byte cap is for all datasets together.
  const uint64_t cap_each = opt.cache_bytes / dataset_dirs.size();
  for (const auto& d : dataset_dirs) datasets.push_back(open_dataset(d, cap_each));

  const foam::Case cs = foam::Case::open(case_dir);
  Report report;
  report.case_dir = case_dir;
  report.rel_eps = opt.rel_eps;
  report.time = cs.resolve_time(opt.time ? opt.time : std::optional<std::string>(datasets[0]->manifest.source_time));

  std::vector<CaseField> fields;
  for (auto& ds : datasets) {
    const auto& times = ds->manifest.times;
    auto t = std::find(times.begin(), times.end(), report.time);
    if (t == times.end())
      throw std::runtime_error(ds->rep.dir.string() + ": dataset has no time '" + report.time + "' (built from time '" +
                               ds->manifest.source_time + "')");
    ds->time_index = static_cast<uint32_t>(t - times.begin());
    ds->rep.max_lod = ds->manifest.max_lod;
    ds->rep.halo = ds->manifest.halo;
    ds->rep.dims = ds->manifest.grid.dims;
    ds->rep.region_size = ds->manifest.grid.requested_size;
    bind_quantities(*ds, fields);
    ds->rep.has_flags = ds->flags_index >= 0;
    count_bytes(*ds);
    classify_regions(*ds);
  }
  const auto quantities = case_quantities(cs, report.time, fields, *datasets.front());
  quantities->prepare(report.time, {});
  scan_fields(cs, *quantities, report.time, fields, opt.chunk_cells);
  for (const auto& f : fields) report.invalid_cells.emplace_back(f.name, f.invalid);
  for (auto& ds : datasets) init_stats(*ds, fields, opt.rel_eps);

  foam::ReadOptions ropt;
  ropt.centres = opt.centres;
  std::vector<glm::dvec3> centres;
  std::vector<const double*> values(fields.size());
  CellSamples tmp;
  for (size_t pi = 0; pi < cs.piece_count(); ++pi) {
    const foam::Piece& piece = cs.piece(pi);
    auto cstream = piece.centres(ropt);
    std::vector<AlignedField> fstreams;
    // The derived quantities of a piece are computed once, read in step with each other.
    for (size_t fi = 0; fi < fields.size(); ++fi)
      fstreams.emplace_back(quantities->open(pi, report.time, fi), fields[fi].components);
    auto mismatch = [&](size_t fi) {
      return std::runtime_error(piece.root().string() + ": field '" + fields[fi].name +
                                "' has a different cell count than the mesh");
    };
    while (cstream->next(centres, opt.chunk_cells)) {
      for (size_t fi = 0; fi < fields.size(); ++fi) {
        values[fi] = fstreams[fi].take(centres.size(), opt.chunk_cells);
        if (!values[fi]) throw mismatch(fi);
      }
      for (size_t k = 0; k < centres.size(); ++k)
        for (auto& ds : datasets) compare_cell(*ds, centres[k], values, k, tmp);
      report.cells += static_cast<int64_t>(centres.size());
    }
    for (size_t fi = 0; fi < fields.size(); ++fi)
      if (!fstreams[fi].at_end(opt.chunk_cells)) throw mismatch(fi);
  }

  for (auto& ds : datasets) {
    for (size_t mi = 0; mi < ds->rep.metrics.size(); ++mi) {
      const double range = ds->rep.metrics[mi].range();
      std::vector<LodResult> per_lod(ds->stats[mi].size());
      for (size_t lod = 0; lod < per_lod.size(); ++lod)
        for (int method = 0; method < kMethods; ++method)
          for (int cls = 0; cls < 3; ++cls) per_lod[lod][method][cls] = ds->stats[mi][lod][method][cls].summary(range);
      ds->rep.results.push_back(std::move(per_lod));
    }
    ds->rep.cache_hits = ds->cache->hits();
    ds->rep.cache_misses = ds->cache->misses();
    ds->rep.cache_peak_bytes = ds->cache->peak_bytes();
    report.datasets.push_back(std::move(ds->rep));
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

}  // namespace cfdtiles::accuracy
