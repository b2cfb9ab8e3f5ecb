// `cfdtiles-preprocess inspect CASE [--time T] [--json]`: a user's first look at a case —
// the mesh (a decomposed case's whole mesh), patches, bounds, the times and which fields each
// has, and per field of one time its class, dimensions, range and the number of NaN/Inf
// values; fields that cannot be read (values on points or faces, #codeStream) are listed with
// the reason. Everything is streamed through cfdtiles_foam.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>

#include "args.hpp"
#include "cfdtiles/foam/case.hpp"
#include "cfdtiles/foam/quantities.hpp"
#include "command.hpp"

namespace cfdtiles::cli {
namespace {

// Range of one field over all pieces; anything but a scalar by magnitude (and per component).
struct FieldStats {
  foam::FieldInfo info;
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  std::vector<double> cmin, cmax;
  int64_t nan = 0;
  int64_t inf = 0;
  int64_t cells = 0;
};

FieldStats field_stats(const foam::Case& c, const std::string& time, const foam::FieldInfo& info) {
  FieldStats s;
  s.info = info;
  if (!info.readable()) return s;
  const size_t comps = static_cast<size_t>(info.components);
  const auto weights = foam::magnitude_weights(foam::value_type_of(info.cls), info.components);
  s.cmin.assign(comps, INFINITY);
  s.cmax.assign(comps, -INFINITY);
  std::vector<double> v;
  for (size_t p = 0; p < c.piece_count(); ++p) {
    auto stream = c.piece(p).field(time, info.name);
    while (stream->next(v, 1 << 16)) {
      for (size_t i = 0; i + comps <= v.size(); i += comps) {
        ++s.cells;
        double sq = 0;
        bool finite = true;
        for (size_t k = 0; k < comps; ++k) {
          double x = v[i + k];
          if (std::isnan(x)) {
            ++s.nan;
            finite = false;
          } else if (std::isinf(x)) {
            ++s.inf;
            finite = false;
          } else {
            s.cmin[k] = std::min(s.cmin[k], x);
            s.cmax[k] = std::max(s.cmax[k], x);
          }
          sq += weights[k] * (x * x);
        }
        if (!finite) continue;
        double m = comps == 1 && weights[0] == 1 ? v[i] : std::sqrt(sq);
        s.min = std::min(s.min, m);
        s.max = std::max(s.max, m);
      }
    }
  }
  return s;
}

// The field names of every time folder (headers only) and whether it holds a mesh of its own.
struct TimeFields {
  std::string time;
  std::vector<std::string> fields;
  bool mesh = false;
};

std::vector<TimeFields> fields_per_time(const foam::Case& c) {
  std::vector<TimeFields> out;
  for (const auto& t : c.times()) {
    TimeFields tf{t, {}, false};
    for (const auto& f : c.fields(t)) tf.fields.push_back(f.name);
    std::error_code ec;
    for (size_t p = 0; p < c.piece_count() && !tf.mesh; ++p)
      tf.mesh = std::filesystem::exists(foam::on_disk(c.piece(p).root() / t / "polyMesh"), ec);
    out.push_back(std::move(tf));
  }
  return out;
}

std::string joined(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : " ") + s;
  return out.empty() ? "(none)" : out;
}

nlohmann::json number_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

std::string fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

nlohmann::json field_json(const FieldStats& s) {
  nlohmann::json f = {{"name", s.info.name},
                      {"class", s.info.cls},
                      {"components", s.info.components},
                      {"dimensions", s.info.dimensions},
                      {"units", foam::units_from_dimensions(s.info.dimensions)},
                      {"uniform", s.info.uniform},
                      {"readable", s.info.readable()}};
  if (!s.info.readable()) {
    f["unreadable"] = s.info.unreadable;
    return f;
  }
  f["min"] = number_or_null(s.min);
  f["max"] = number_or_null(s.max);
  f["nan"] = s.nan;
  f["inf"] = s.inf;
  if (s.info.components > 1) {
    f["component_min"] = nlohmann::json::array();
    f["component_max"] = nlohmann::json::array();
    for (size_t k = 0; k < s.cmin.size(); ++k) {
      f["component_min"].push_back(number_or_null(s.cmin[k]));
      f["component_max"].push_back(number_or_null(s.cmax[k]));
    }
  }
  return f;
}

void print_text(const foam::Case& c, const foam::Case::WholeMesh& w, const foam::Bounds& b, const std::string& time,
                const std::vector<FieldStats>& stats, const std::vector<TimeFields>& per_time) {
  const foam::MeshInfo& m = w.mesh;
  std::cout << "case      " << c.dir().string() << " ("
            << (c.decomposed() ? std::string(c.collated() ? "collated" : "decomposed") + ", " +
                                     std::to_string(c.piece_count()) + " processors"
                               : "reconstructed")
            << ")\n";
  std::cout << "mesh      " << m.n_cells << " cells, " << m.n_points << " points, " << m.n_faces << " faces ("
            << m.n_internal_faces << " internal); " << m.format << ", label " << m.label_bits << ", scalar "
            << m.scalar_bits << "\n";
  if (b.empty()) {
    std::cout << "bounds    (no points)\n";
  } else {
    std::cout << "bounds    (" << fmt(b.min.x) << " " << fmt(b.min.y) << " " << fmt(b.min.z) << ") .. (" << fmt(b.max.x)
              << " " << fmt(b.max.y) << " " << fmt(b.max.z) << ")\n";
  }
  std::cout << "patches   " << m.patches.size() << "\n";
  for (const auto& p : m.patches) {
    char line[256];
    std::snprintf(line, sizeof line, "  %-24s %-16s %lld faces\n", p.name.c_str(), p.type.c_str(),
                  static_cast<long long>(p.n_faces));
    std::cout << line;
  }
  if (w.processor_patches > 0)
    std::cout << "  (processor patches: " << w.processor_patches << " between the " << c.piece_count()
              << " processors, " << w.shared_faces << " faces shared, counted once above; shared points from "
              << w.shared_points_from << ")\n";
  std::cout << "times     " << c.times().size() << ": " << foam::Case::list_text(c.times()) << "\n";
  // Fields per time; a run of times with the same fields (and no mesh of their own) is one line.
  for (size_t i = 0; i < per_time.size();) {
    size_t j = i + 1;
    while (j < per_time.size() && per_time[j].fields == per_time[i].fields && !per_time[j].mesh && !per_time[i].mesh)
      ++j;
    const std::string when =
        j - i == 1 ? per_time[i].time
                   : per_time[i].time + " .. " + per_time[j - 1].time + " (" + std::to_string(j - i) + " times)";
    char line[256];
    std::snprintf(line, sizeof line, "  %-28s ", when.c_str());
    std::cout << line << joined(per_time[i].fields)
              << (per_time[i].mesh ? "  + polyMesh (the mesh changes here: cannot be built)" : "") << "\n";
    i = j;
  }
  if (time.empty()) return;
  std::cout << "fields at " << time << ": " << stats.size() << "\n";
  for (const auto& s : stats) {
    char line[1024];
    std::string units = foam::units_from_dimensions(s.info.dimensions);
    if (!s.info.readable()) {
      std::snprintf(line, sizeof line, "  %-12s %-15s [%s]  not readable: %s\n", s.info.name.c_str(),
                    s.info.cls.c_str(), units.c_str(), s.info.unreadable.c_str());
    } else {
      std::snprintf(line, sizeof line, "  %-12s %-15s [%s]%s  min %s  max %s%s  NaN %lld  Inf %lld\n",
                    s.info.name.c_str(), s.info.cls.c_str(), units.c_str(), s.info.uniform ? " uniform" : "",
                    fmt(s.min).c_str(), fmt(s.max).c_str(), s.info.components > 1 ? " (magnitude)" : "",
                    static_cast<long long>(s.nan), static_cast<long long>(s.inf));
    }
    std::cout << line;
  }
}

void declare(Args& a) {
  a.positional("CASE",
               "an OpenFOAM case directory (reconstructed or processorN/ decomposed: the whole mesh is "
               "reported, shared points and faces once)")
      .value("time", "T", "the time directory to report fields of (default: the latest with fields)")
      .flag("json", "machine-readable output");
}

int run_inspect(const Args& args) {
  if (args.positionals().size() != 1) throw UsageError("expected one CASE directory");
  foam::Case c = foam::Case::open(args.positionals()[0]);
  std::string time = c.resolve_time(args.get("time"));
  const foam::Case::WholeMesh w = c.whole_mesh();
  foam::Bounds b = c.point_bounds();
  std::vector<FieldStats> stats;
  for (const auto& f : c.fields(time)) stats.push_back(field_stats(c, time, f));
  const std::vector<TimeFields> per_time = fields_per_time(c);
  if (!args.flag("json")) {
    print_text(c, w, b, time, stats, per_time);
    return 0;
  }
  const foam::MeshInfo& m = w.mesh;
  nlohmann::json j;
  j["case"] = c.dir().string();
  j["decomposed"] = c.decomposed();
  j["collated"] = c.collated();
  j["pieces"] = c.piece_count();
  j["cells"] = m.n_cells;
  j["points"] = m.n_points;
  j["faces"] = m.n_faces;
  j["internal_faces"] = m.n_internal_faces;
  j["processor_patches"] = w.processor_patches;
  j["shared_faces"] = w.shared_faces;
  if (c.decomposed()) j["shared_points_from"] = w.shared_points_from;
  j["format"] = m.format;
  j["label_bits"] = m.label_bits;
  j["scalar_bits"] = m.scalar_bits;
  j["bounds"] = {{"min", {b.min.x, b.min.y, b.min.z}}, {"max", {b.max.x, b.max.y, b.max.z}}};
  j["patches"] = nlohmann::json::array();
  for (const auto& p : m.patches) j["patches"].push_back({{"name", p.name}, {"type", p.type}, {"faces", p.n_faces}});
  j["times"] = c.times();
  j["time_fields"] = nlohmann::json::array();
  for (const auto& tf : per_time)
    j["time_fields"].push_back({{"time", tf.time}, {"fields", tf.fields}, {"mesh", tf.mesh}});
  j["time"] = time;
  j["fields"] = nlohmann::json::array();
  for (const auto& s : stats) j["fields"].push_back(field_json(s));
  std::cout << j.dump(2) << "\n";
  return 0;
}

const Registration reg{"inspect", "print a case's mesh sizes, patches, bounds, times and field ranges",
                       "Reads the mesh and one time's fields of CASE and prints their sizes and ranges.", declare,
                       run_inspect};

}  // namespace
}  // namespace cfdtiles::cli
