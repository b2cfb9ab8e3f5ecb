#include "cfdtiles/foam/case.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iterator>
#include <map>

#include "collated.hpp"
#include "fields.hpp"
#include "piece.hpp"

namespace cfdtiles::foam {
namespace {

std::optional<double> time_value(const std::string& name) {
  double v = 0;
  auto [p, ec] = std::from_chars(name.data(), name.data() + name.size(), v);
  if (ec != std::errc() || p != name.data() + name.size()) return std::nullopt;
  return v;
}

// "processor12" -> 12; nullopt for anything else.
std::optional<int> processor_number(const std::string& name, const char* prefix) {
  size_t n = std::char_traits<char>::length(prefix);
  if (name.size() <= n || name.compare(0, n, prefix) != 0) return std::nullopt;
  int v = 0;
  auto [p, ec] = std::from_chars(name.data() + n, name.data() + name.size(), v);
  if (ec != std::errc() || p != name.data() + name.size()) return std::nullopt;
  return v;
}

// The piece roots of a collated case, processor 0 first: <case>/<folder>/processor<k> for the
// folder (processors<N>, or processors<N>_<first>-<last>) that holds processor k. The folders
// must be of one decomposition and hold every processor once.
std::vector<std::filesystem::path> collated_roots(const std::filesystem::path& dir,
                                                  const std::map<std::string, CollatedFolder>& folders) {
  std::string names;
  for (const auto& [name, f] : folders) names += (names.empty() ? "" : ", ") + name;
  const int n = folders.begin()->second.processors;
  std::vector<std::string> owner(static_cast<size_t>(n));
  for (const auto& [name, f] : folders) {
    if (f.processors != n)
      throw FoamError(dir.string() + ": collated folders of different decompositions (" + names +
                      "): keep the folders of one");
    for (int k = f.first; k <= f.last; ++k) {
      if (!owner[static_cast<size_t>(k)].empty())
        throw FoamError(dir.string() + ": processor " + std::to_string(k) + " is in both " +
                        owner[static_cast<size_t>(k)] + " and " + name);
      owner[static_cast<size_t>(k)] = name;
    }
  }
  std::vector<std::filesystem::path> roots;
  for (int k = 0; k < n; ++k) {
    if (owner[static_cast<size_t>(k)].empty())
      throw FoamError(dir.string() + ": no collated folder holds processor " + std::to_string(k) + " of " +
                      std::to_string(n) + " (found " + names + ")");
    roots.push_back(dir / owner[static_cast<size_t>(k)] / ("processor" + std::to_string(k)));
  }
  std::error_code ec;
  for (const auto& [name, f] : folders)
    if (!std::filesystem::is_directory(dir / name / "constant" / "polyMesh", ec))
      throw FoamError((dir / name).string() + ": a collated folder without constant/polyMesh");
  return roots;
}

std::vector<std::string> list_times(const std::filesystem::path& root) {
  std::vector<std::pair<double, std::string>> t;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(root, ec)) {
    if (!e.is_directory(ec)) continue;
    std::string name = e.path().filename().string();
    if (auto v = time_value(name)) t.emplace_back(*v, name);
  }
  std::sort(t.begin(), t.end());
  std::vector<std::string> out;
  for (auto& [v, name] : t) out.push_back(std::move(name));
  return out;
}

}  // namespace

Case Case::open(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw FoamError(dir.string() + ": not a directory (expected an OpenFOAM case)");
  Case c;
  c.dir_ = dir;
  std::map<int, std::filesystem::path> processors;
  std::map<std::string, CollatedFolder> collated;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    if (!e.is_directory(ec)) continue;
    std::string name = e.path().filename().string();
    if (auto n = processor_number(name, "processor")) processors[*n] = e.path();
    if (auto f = parse_collated_folder(name)) collated[name] = *f;
  }
  if (!processors.empty()) {
    c.decomposed_ = true;
    int expect = 0;
    for (const auto& [n, path] : processors) {
      if (n != expect)
        throw FoamError(dir.string() + ": processor folders are not numbered 0.." +
                        std::to_string(processors.size() - 1) + " (processor" + std::to_string(expect) +
                        " is missing)");
      ++expect;
      c.pieces_.push_back(open_piece(path));
    }
  } else if (!collated.empty()) {
    c.decomposed_ = c.collated_ = true;
    forget_block_indexes(dir);
    for (const auto& path : collated_roots(dir, collated)) c.pieces_.push_back(open_piece(path));
  } else {
    if (!std::filesystem::is_directory(dir / "constant" / "polyMesh", ec))
      throw FoamError(dir.string() + ": not an OpenFOAM case (expected constant/polyMesh or processorN/ folders)");
    c.pieces_.push_back(open_piece(dir));
  }
  c.times_ = list_times(on_disk(c.pieces_.front()->root()));
  return c;
}

std::string Case::resolve_time(const std::optional<std::string>& wanted) const {
  if (wanted) {
    auto v = time_value(*wanted);
    for (const auto& t : times_)
      if (t == *wanted || (v && time_value(t) == v)) return t;
    throw FoamError(dir_.string() + ": no time '" + *wanted + "' (times: " + list_text(times_) + ")");
  }
  for (auto it = times_.rbegin(); it != times_.rend(); ++it)
    if (!fields(*it).empty()) return *it;
  return times_.empty() ? std::string() : times_.back();
}

std::string Case::list_text(const std::vector<std::string>& times) {
  constexpr size_t kShown = 24;
  if (times.empty()) return "none";
  std::string out;
  for (size_t i = 0; i < times.size(); ++i) {
    if (times.size() > kShown && i == kShown / 2) {
      out += " ... (" + std::to_string(times.size() - kShown) + " more) ...";
      i = times.size() - kShown / 2;
    }
    out += (out.empty() ? "" : " ") + times[i];
  }
  return out;
}

std::vector<std::string> Case::select_times(const std::string& selection) const {
  auto with_fields = [&](const std::string& t) { return !fields(t).empty(); };
  auto nothing = [&](const std::string& why) {
    return FoamError(dir_.string() + ": --times " + selection + " " + why + " (times: " + list_text(times_) + ")");
  };
  std::vector<std::string> out;
  if (selection == "all") {
    std::copy_if(times_.begin(), times_.end(), std::back_inserter(out), with_fields);
    if (out.empty()) throw nothing("matches nothing: no time folder has fields");
    return out;
  }
  if (selection == "latest") {
    std::string t = resolve_time(std::nullopt);
    if (t.empty()) throw nothing("matches nothing: the case has no time folder");
    return {t};
  }
  if (const size_t colon = selection.find(':'); colon != std::string::npos) {
    const std::string lo = selection.substr(0, colon), hi = selection.substr(colon + 1);
    const auto from = lo.empty() ? std::optional<double>(-INFINITY) : time_value(lo);
    const auto to = hi.empty() ? std::optional<double>(INFINITY) : time_value(hi);
    if (!from || !to || hi.find(':') != std::string::npos || *from > *to)
      throw FoamError("--times " + selection + ": expected FROM:TO with FROM <= TO (numbers; either may be left out)");
    for (const auto& t : times_) {
      const double v = *time_value(t);
      if (v >= *from && v <= *to && with_fields(t)) out.push_back(t);
    }
    if (out.empty()) throw nothing("matches no time with fields");
    return out;
  }
  size_t start = 0;
  while (start <= selection.size()) {
    size_t comma = selection.find(',', start);
    if (comma == std::string::npos) comma = selection.size();
    const std::string name = selection.substr(start, comma - start);
    if (name.empty()) throw FoamError("--times " + selection + ": empty time name in the list");
    out.push_back(resolve_time(name));
    start = comma + 1;
  }
  std::sort(out.begin(), out.end(), [](const std::string& a, const std::string& b) {
    return *time_value(a) < *time_value(b);
  });
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::optional<std::filesystem::path> Case::time_mesh(const std::string& last) const {
  const auto end = time_value(last);
  std::error_code ec;
  for (const auto& t : times_) {
    if (end && *time_value(t) > *end) break;
    for (const auto& p : pieces_)
      if (std::filesystem::exists(on_disk(p->root() / t / "polyMesh"), ec)) return on_disk(p->root() / t / "polyMesh");
  }
  return std::nullopt;
}

MeshInfo Case::mesh_totals() const {
  MeshInfo total = pieces_.front()->mesh();
  total.n_points = total.n_faces = total.n_internal_faces = total.n_cells = 0;
  total.patches.clear();
  for (const auto& p : pieces_) {
    const MeshInfo& m = p->mesh();
    total.n_points += m.n_points;
    total.n_faces += m.n_faces;
    total.n_internal_faces += m.n_internal_faces;
    total.n_cells += m.n_cells;
    for (const auto& patch : m.patches) {
      auto it = std::find_if(total.patches.begin(), total.patches.end(),
                             [&](const Patch& q) { return q.name == patch.name; });
      if (it == total.patches.end()) {
        total.patches.push_back(patch);
      } else {
        it->n_faces += patch.n_faces;
      }
    }
  }
  return total;
}

Bounds Case::point_bounds() const {
  Bounds b;
  bool first = true;
  for (const auto& p : pieces_) {
    Bounds pb = p->point_bounds();
    if (pb.empty()) continue;
    if (first) {
      b = pb;
      first = false;
    } else {
      b.min = glm::dvec3(std::min(b.min.x, pb.min.x), std::min(b.min.y, pb.min.y), std::min(b.min.z, pb.min.z));
      b.max = glm::dvec3(std::max(b.max.x, pb.max.x), std::max(b.max.y, pb.max.y), std::max(b.max.z, pb.max.z));
    }
  }
  if (first) {
    b.min = glm::dvec3(1.0);
    b.max = glm::dvec3(0.0);
  }
  return b;
}

std::filesystem::path on_disk(const std::filesystem::path& p) { return on_disk_path(p); }

uint64_t stored_bytes(const std::filesystem::path& p) {
  std::error_code ec;
  auto ref = collated_ref(p);
  if (!ref) {
    if (std::filesystem::is_regular_file(p, ec)) return std::filesystem::file_size(p, ec);
    uint64_t total = 0;
    for (const auto& e : std::filesystem::directory_iterator(p, ec))
      if (e.is_regular_file(ec)) total += e.file_size(ec);
    return total;
  }
  auto block_bytes = [&](const std::filesystem::path& container) -> uint64_t {
    try {
      return locate_block(container, ref->block, ref->processor).size;
    } catch (const FoamError&) {
      return 0;  // a file that is not a container of this piece is none of its bytes
    }
  };
  if (std::filesystem::is_regular_file(ref->container, ec)) return block_bytes(ref->container);
  uint64_t total = 0;
  for (const auto& e : std::filesystem::directory_iterator(ref->container, ec))
    if (e.is_regular_file(ec)) total += block_bytes(e.path());
  return total;
}

std::vector<FieldInfo> Case::fields(const std::string& time) const {
  if (time.empty()) return {};
  return pieces_.front()->fields(time);
}

}  // namespace cfdtiles::foam
