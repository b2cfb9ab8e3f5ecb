#include "cfdtiles/accuracy/report.hpp"

#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "cfdtiles/accuracy/svg_plot.hpp"

namespace cfdtiles::accuracy {
namespace {

// JSON has no Inf/NaN: report them as strings so the file stays valid.
nlohmann::json number(double v) {
  if (std::isfinite(v)) return v;
  return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
}

nlohmann::json summary_json(const ErrorSummary& s) {
  return {{"count", s.count},
          {"mae", number(s.mae)},
          {"rmse", number(s.rmse)},
          {"nrmse", number(s.nrmse)},
          {"nrmse_defined", s.nrmse_defined},
          {"max", number(s.max_abs)},
          {"p99", number(s.p99_abs)},
          {"mean_rel", number(s.mean_rel)},
          {"rel_count", s.rel_count},
          {"rel_excluded", s.rel_excluded},
          {"non_finite", s.non_finite}};
}

std::string g(double v, int digits = 3) {
  if (!std::isfinite(v)) return std::isnan(v) ? "nan" : "inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string pct(double v) { return g(100 * v, 3) + " %"; }

// A metric name inside a Markdown table cell: "|U|" must not end the cell.
std::string md_cell(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

// NRMSE of a class with no cells is not 0 %, it is absent.
std::string class_pct(const ErrorSummary& s) { return s.count ? pct(s.nrmse) : "-"; }

uint64_t value_bytes(const DatasetReport& d, int lod) {
  uint64_t b = 0;
  for (const auto& q : d.quantities)
    if (q.name != "_flags" && lod < static_cast<int>(q.lods.size())) b += q.lods[lod].stored;
  return b;
}

}  // namespace

std::string encoding_label(const DatasetReport& d) {
  std::set<std::string> encs;
  std::string all;
  for (const auto& q : d.quantities) {
    if (q.name == "_flags") continue;
    encs.insert(q.encoding);
    all += (all.empty() ? "" : ",") + q.name + ":" + q.encoding;
  }
  return encs.size() == 1 ? *encs.begin() : all;
}

nlohmann::json report_json(const Report& r) {
  nlohmann::json j;
  j["tool"] = "cfdtiles-preprocess accuracy";
  j["case"] = r.case_dir.string();
  j["time"] = r.time;
  j["cells"] = r.cells;
  j["rel_eps"] = r.rel_eps;
  j["seconds"] = r.seconds;
  j["invalid_cells"] = nlohmann::json::object();
  for (const auto& [name, n] : r.invalid_cells) j["invalid_cells"][name] = n;
  j["notes"] = {{"nrmse",
                 "rmse / (max - min of the original cell values); for a vector's magnitude and difference norm the "
                 "range of the magnitude"},
                {"p99", "upper edge of a log-spaced histogram bin (50 per decade): at most 4.7 % above the true value"},
                {"mean_rel",
                 "mean of |new - old| / |old| over cells with |old| >= rel_eps * range; others counted in "
                 "rel_excluded"},
                {"classes", "dense = regions whose cell count >= the median over non-empty regions; sparse = the rest"},
                {"trilinear",
                 "flag-aware: of the 8 texels around t = h + u * 2^lod - 0.5 (clamped into the tile, halo included), "
                 "only the measured ones (_flags bit 0 clear) with their trilinear weights renormalised; plain "
                 "trilinear when none is measured or the dataset has no _flags"},
                {"trilinear_plain", "all 8 texels with their trilinear weights, as a GPU LINEAR sampler does"}};
  j["datasets"] = nlohmann::json::array();
  for (const auto& d : r.datasets) {
    nlohmann::json dj;
    dj["dir"] = d.dir.string();
    dj["encoding"] = encoding_label(d);
    dj["max_lod"] = d.max_lod;
    dj["halo"] = d.halo;
    dj["flags"] = d.has_flags;
    dj["grid"] = {{"dims", d.dims}, {"requested_size", d.region_size}};
    dj["classes"] = {{"median_cells", d.median_cells},
                     {"dense_regions", d.dense_regions},
                     {"sparse_regions", d.sparse_regions},
                     {"dense_cells", d.dense_cells},
                     {"sparse_cells", d.sparse_cells}};
    dj["cells_without_tiles"] = d.cells_without_tiles;
    dj["cells_outside_bounds"] = d.cells_outside_bounds;
    dj["cache"] = {{"hits", d.cache_hits}, {"misses", d.cache_misses}, {"peak_bytes", d.cache_peak_bytes}};
    for (const auto& q : d.quantities) {
      nlohmann::json qj = {{"name", q.name}, {"encoding", q.encoding}, {"components", q.components}};
      for (size_t lod = 0; lod < q.lods.size(); ++lod) {
        const LodBytes& b = q.lods[lod];
        const uint64_t texels = b.voxels;  // one texel channel per component
        qj["lods"].push_back({{"lod", lod},
                              {"tiles", b.tiles},
                              {"stored_bytes", b.stored},
                              {"raw_bytes", b.raw},
                              {"gpu_bytes_r16f", q.name == "_flags" ? texels : 2 * texels},
                              {"gpu_bytes_r32f", q.name == "_flags" ? texels : 4 * texels}});
      }
      dj["quantities"].push_back(qj);
    }
    for (size_t mi = 0; mi < d.metrics.size(); ++mi) {
      const Metric& m = d.metrics[mi];
      nlohmann::json mj = {{"name", m.name},       {"quantity", m.quantity}, {"kind", m.kind},
                           {"min", number(m.min)}, {"max", number(m.max)},   {"range", number(m.range())}};
      for (size_t lod = 0; lod < d.results[mi].size(); ++lod) {
        nlohmann::json lj = {{"lod", lod}};
        for (int method = 0; method < kMethods; ++method)
          for (int cls = 0; cls < 3; ++cls)
            lj[kMethodNames[method]][kClassNames[cls]] = summary_json(d.results[mi][lod][method][cls]);
        mj["lods"].push_back(lj);
      }
      dj["metrics"].push_back(mj);
    }
    j["datasets"].push_back(dj);
  }
  return j;
}

std::string report_markdown(const Report& r) {
  std::ostringstream o;
  o << "Case `" << r.case_dir.string() << "`, time " << r.time << ", " << r.cells << " cells";
  for (const auto& [name, n] : r.invalid_cells)
    if (n) o << ", " << n << " non-finite `" << name << "` cells skipped";
  o << ". NRMSE = RMSE / range of the original cells; rel = mean |new-old|/|old| over cells with |old| >= "
    << g(r.rel_eps)
    << " x range (excluded cells counted). Dense regions: cells >= median of non-empty regions. "
       "Trilinear (tri) = flag-aware: inferred voxels (no cell centre) left out, weights renormalised; tri plain = all "
       "8 voxels, as GPU LINEAR sampling.\n\n";
  for (const auto& d : r.datasets) {
    o << "### `" << d.dir.filename().string() << "` (" << encoding_label(d) << ", m = " << g(d.region_size, 6)
      << ", grid " << d.dims[0] << "x" << d.dims[1] << "x" << d.dims[2] << ", halo " << d.halo << ", "
      << d.dense_regions << " dense / " << d.sparse_regions << " sparse regions, median " << d.median_cells
      << " cells)\n\n";
    if (!d.has_flags) o << "No `_flags` quantity: \"trilinear\" is plain trilinear.\n\n";
    if (d.cells_without_tiles) o << "**" << d.cells_without_tiles << " cells fell in regions without tiles.**\n\n";
    if (d.cells_outside_bounds) o << d.cells_outside_bounds << " cells outside the study area were not compared.\n\n";
    // "tri" = flag-aware trilinear (inferred texels left out); "tri plain" = GPU LINEAR sampling.
    o << "| metric | LoD | value bytes | NRMSE nearest | NRMSE tri plain | NRMSE trilinear | NRMSE tri dense | NRMSE "
         "tri "
         "sparse | MAE tri | max tri | p99 tri | rel tri (excluded) |\n";
    o << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (size_t mi = 0; mi < d.metrics.size(); ++mi) {
      for (size_t lod = 0; lod < d.results[mi].size(); ++lod) {
        const auto& res = d.results[mi][lod];
        const ErrorSummary& t = res[kTrilinear][kAll];
        o << "| " << md_cell(d.metrics[mi].name) << " | " << lod << " | " << value_bytes(d, static_cast<int>(lod))
          << " | " << pct(res[kNearest][kAll].nrmse) << " | " << pct(res[kTrilinearPlain][kAll].nrmse) << " | "
          << pct(t.nrmse) << " | " << class_pct(res[kTrilinear][kDense]) << " | " << class_pct(res[kTrilinear][kSparse])
          << " | " << g(t.mae) << " | " << g(t.max_abs) << " | " << g(t.p99_abs) << " | " << pct(t.mean_rel) << " ("
          << t.rel_excluded << ") |\n";
      }
    }
    o << "\n";
  }
  return o.str();
}

std::string report_svg(const Report& r) {
  // One error panel per scalar / magnitude metric, then the bytes panel; a dataset keeps its
  // colour in every panel, so each line is one encoding.
  std::vector<Panel> panels;
  if (r.datasets.empty()) return svg_plot(panels);
  for (const Metric& metric : r.datasets[0].metrics) {
    if (metric.kind == "vector") continue;  // the magnitude says enough in a plot
    Panel err{"NRMSE of " + metric.name + " against LoD (solid: trilinear, dotted: plain trilinear, dashed: nearest)",
              "LoD",
              "NRMSE",
              true,
              {}};
    for (size_t di = 0; di < r.datasets.size(); ++di) {
      const DatasetReport& d = r.datasets[di];
      for (size_t mi = 0; mi < d.metrics.size(); ++mi) {
        if (d.metrics[mi].name != metric.name) continue;
        const std::string enc = encoding_label(d);
        Series tri{enc + " trilinear", {}, static_cast<int>(di), Dash::solid};
        Series plain{enc + " trilinear plain", {}, static_cast<int>(di), Dash::dotted};
        Series near{enc + " nearest", {}, static_cast<int>(di), Dash::dashed};
        for (size_t lod = 0; lod < d.results[mi].size(); ++lod) {
          tri.points.emplace_back(lod, d.results[mi][lod][kTrilinear][kAll].nrmse);
          plain.points.emplace_back(lod, d.results[mi][lod][kTrilinearPlain][kAll].nrmse);
          near.points.emplace_back(lod, d.results[mi][lod][kNearest][kAll].nrmse);
        }
        err.series.push_back(std::move(tri));
        // Without flags the two trilinear lines coincide: one is enough.
        if (d.has_flags) err.series.push_back(std::move(plain));
        err.series.push_back(std::move(near));
      }
    }
    panels.push_back(std::move(err));
  }
  Panel bytes{"Stored value-tile bytes against LoD", "LoD", "bytes", true, {}};
  for (size_t di = 0; di < r.datasets.size(); ++di) {
    const DatasetReport& d = r.datasets[di];
    Series b{encoding_label(d), {}, static_cast<int>(di), Dash::solid};
    for (int lod = 0; lod <= d.max_lod; ++lod) b.points.emplace_back(lod, static_cast<double>(value_bytes(d, lod)));
    bytes.series.push_back(std::move(b));
  }
  panels.push_back(std::move(bytes));
  return svg_plot(panels);
}

}  // namespace cfdtiles::accuracy
