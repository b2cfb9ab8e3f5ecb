#include "mesh_files.hpp"

#include <algorithm>
#include <charconv>
#include <cstring>

#include "collated.hpp"

namespace cfdtiles::foam {
namespace {

void check_class(Scanner& sc, const FoamHeader& h, const std::vector<std::string>& classes, const char* what) {
  if (!h.present || h.cls.empty()) return;
  if (std::find(classes.begin(), classes.end(), h.cls) != classes.end()) return;
  std::string list;
  for (const auto& c : classes) list += (list.empty() ? "" : " or ") + c;
  throw FoamError(sc.path().string() + ": unknown class '" + h.cls + "' for " + what + " (expected " + list + ")");
}

// "nPoints:218801  nCells:185237 ..." -> 185237
std::optional<int64_t> note_value(const std::string& note, const char* key) {
  size_t p = note.find(key);
  if (p == std::string::npos) return std::nullopt;
  p += std::strlen(key);
  int64_t v = 0;
  auto [end, ec] = std::from_chars(note.data() + p, note.data() + note.size(), v);
  if (ec != std::errc()) return std::nullopt;
  return v;
}

int64_t max_label_plus_one(const std::filesystem::path& path, const char* what) {
  ListFile f(path, Elem::label, {"labelList"}, what);
  std::vector<int64_t> chunk(1 << 16);
  int64_t top = 0;
  while (f.list().remaining() > 0) {
    size_t n = static_cast<size_t>(std::min<int64_t>(f.list().remaining(), static_cast<int64_t>(chunk.size())));
    f.list().read_labels(chunk.data(), n, 0, INT64_MAX);
    for (size_t i = 0; i < n; ++i) top = std::max(top, chunk[i] + 1);
  }
  f.list().finish();
  return top;
}

}  // namespace

std::optional<std::filesystem::path> try_find_file(const std::filesystem::path& dir, const std::string& name) {
  std::error_code ec;
  // A path of a collated piece stands for its block of the container file (collated.hpp).
  auto there = [&](const std::filesystem::path& p) {
    return std::filesystem::is_regular_file(p, ec) || std::filesystem::is_regular_file(on_disk_path(p), ec);
  };
  auto plain = dir / name;
  if (there(plain)) return plain;
  auto gz = dir / (name + ".gz");
  if (there(gz)) return gz;
  return std::nullopt;
}

std::filesystem::path find_file(const std::filesystem::path& dir, const std::string& name) {
  if (auto p = try_find_file(dir, name)) return *p;
  throw FoamError((dir / name).string() + ": missing file (neither " + name + " nor " + name + ".gz exists)");
}

ListFile::ListFile(const std::filesystem::path& path, Elem elem, const std::vector<std::string>& classes,
                   const char* what)
    : sc_(std::make_unique<Scanner>(path)) {
  header_ = read_header(*sc_);
  check_class(*sc_, header_, classes, what);
  list_.emplace(*sc_, header_, elem, what);
}

FaceReader::FaceReader(const std::filesystem::path& path, int64_t n_points)
    : path_(path), n_points_(n_points), sc_(std::make_unique<Scanner>(path)) {
  header_ = read_header(*sc_);
  check_class(*sc_, header_, {"faceList", "faceCompactList"}, "faces");
  compact_ = header_.cls == "faceCompactList";
  if (!compact_) {
    n_faces_ = sc_->read_int("the number of faces");
    if (n_faces_ < 0) sc_->fail("a non-negative number of faces");
    sc_->expect('(', "opening the list of faces");
    if (header_.label_bytes == 0) header_.label_bytes = 4;
    return;
  }
  offsets_.emplace(*sc_, header_, Elem::label, "faces offsets");
  if (offsets_->uniform()) sc_->fail("a non-uniform offsets list in a faceCompactList");
  n_faces_ = std::max<int64_t>(0, offsets_->size() - 1);
  FoamHeader labels_header = header_;
  labels_header.label_bytes = offsets_->format().label_bytes;
  header_.label_bytes = labels_header.label_bytes;
  // Second cursor: skip the offsets list to reach the flat label list.
  labels_sc_ = std::make_unique<Scanner>(path);
  read_header(*labels_sc_);
  {
    ListReader skip(*labels_sc_, labels_header, Elem::label, "faces offsets");
    skip.skip(static_cast<size_t>(skip.size()));
    labels_sc_->expect(')', "closing the faces offsets list");
  }
  labels_.emplace(*labels_sc_, labels_header, Elem::label, "faces labels");
  if (offsets_->size() > 0) {
    int64_t first = 0;
    offsets_->read_labels(&first, 1, 0, 1);
  }
}

void FaceReader::fail_face(int64_t face, const std::string& msg) const {
  std::string where = header_.binary ? path_.string() + ": byte offset " + std::to_string(sc_->offset()) : sc_->where();
  throw FoamError(where + ": face " + std::to_string(face) + ": " + msg);
}

void FaceReader::skip(int64_t n) {
  n = std::clamp<int64_t>(n, 0, n_faces_ - done_);
  if (compact_ && header_.binary && n > 0) {
    // The offsets say where the skipped faces end in the label list: skip both by length.
    offsets_->skip(static_cast<size_t>(n - 1));
    int64_t end = 0;
    offsets_->read_labels(&end, 1, last_offset_, INT64_MAX);
    if (end - last_offset_ > labels_->remaining())
      labels_sc_->fail("faces label list of at least " + std::to_string(end) + " labels, it holds " +
                       std::to_string(labels_->size()));
    labels_->skip(static_cast<size_t>(end - last_offset_));
    last_offset_ = end;
    done_ += n;
    return;
  }
  std::vector<int64_t> offsets, labels;
  while (n > 0) n -= static_cast<int64_t>(next(static_cast<size_t>(std::min<int64_t>(n, 1 << 14)), offsets, labels));
}

size_t FaceReader::next(size_t max_faces, std::vector<int64_t>& offsets, std::vector<int64_t>& labels) {
  offsets.clear();
  offsets.push_back(0);
  // A faceCompactList chunk overwrites `labels` whole after one resize, so it is not cleared
  // here: clear() + resize() would zero-fill it again for every chunk (~128 MB of memset per
  // 1 M cells). A faceList chunk appends.
  if (!compact_) labels.clear();
  size_t n = static_cast<size_t>(std::min<int64_t>(static_cast<int64_t>(max_faces), n_faces_ - done_));
  if (n == 0) {
    labels.clear();
    if (done_ == n_faces_ && !closed_) {
      if (compact_) {
        if (offsets_->remaining() == 0 && labels_->remaining() > 0)
          labels_sc_->fail("the faces label list to end at offset " + std::to_string(last_offset_) + ", it holds " +
                           std::to_string(labels_->size()));
        if (offsets_->size() > 0) offsets_->finish();
        labels_->finish();
      } else {
        if (header_.binary) {
          if (sc_->peek() != ')') sc_->fail_binary("')' closing the list of faces");
          sc_->next();
        } else {
          sc_->expect(')', "closing the list of faces (the list holds more faces than its count)");
        }
      }
      closed_ = true;
    }
    return 0;
  }
  size_t got = compact_ ? next_compact(n, offsets, labels) : next_list(n, offsets, labels);
  done_ += static_cast<int64_t>(got);
  return got;
}

size_t FaceReader::next_list(size_t n, std::vector<int64_t>& offsets, std::vector<int64_t>& labels) {
  for (size_t i = 0; i < n; ++i) {
    int64_t face = done_ + static_cast<int64_t>(i);
    int64_t count = 0;
    if (!sc_->try_int(count)) {
      Token t = sc_->next();
      fail_face(face, "expected the face's point count, found " + t.describe() +
                          (t.is(')') ? " (the list is shorter than its count)" : "") +
                          (t.kind == Token::eof ? " (the file is truncated)" : ""));
    }
    if (count < 3 || count > (1 << 20)) fail_face(face, "expected 3 or more points, found " + std::to_string(count));
    sc_->expect('(', "opening a face's point list");
    size_t base = labels.size();
    labels.resize(base + static_cast<size_t>(count));
    int64_t* out = labels.data() + base;
    if (header_.binary) {
      if (header_.label_bytes == 8) {
        sc_->read_raw(out, static_cast<size_t>(count) * 8, "face labels");
      } else {
        int32_t tmp[64];
        for (int64_t k = 0; k < count; k += 64) {
          int64_t m = std::min<int64_t>(64, count - k);
          sc_->read_raw(tmp, static_cast<size_t>(m) * 4, "face labels");
          for (int64_t j = 0; j < m; ++j) out[k + j] = tmp[j];
        }
      }
    } else {
      for (int64_t k = 0; k < count; ++k)
        if (!sc_->try_int(out[k])) {
          Token t = sc_->next();
          fail_face(face, "expected point label " + std::to_string(k) + " of " + std::to_string(count) + ", found " +
                              t.describe());
        }
    }
    for (int64_t k = 0; k < count; ++k)
      if (out[k] < 0 || out[k] >= n_points_)
        fail_face(face, "point label " + std::to_string(out[k]) + " is out of range, expected [0, " +
                            std::to_string(n_points_) + ") (the points list has " + std::to_string(n_points_) +
                            " points)");
    sc_->expect(')', "closing a face's point list");
    offsets.push_back(static_cast<int64_t>(labels.size()));
  }
  return n;
}

size_t FaceReader::next_compact(size_t n, std::vector<int64_t>& offsets, std::vector<int64_t>& labels) {
  scratch_.resize(n);
  offsets_->read_labels(scratch_.data(), n, last_offset_, INT64_MAX);
  int64_t prev = last_offset_;
  for (size_t i = 0; i < n; ++i) {
    int64_t count = scratch_[i] - prev;
    if (count < 3)
      fail_face(done_ + static_cast<int64_t>(i),
                "expected 3 or more points, the offsets give " + std::to_string(count));
    offsets.push_back(scratch_[i] - last_offset_);
    prev = scratch_[i];
  }
  int64_t total = prev - last_offset_;
  if (total > labels_->remaining())
    labels_sc_->fail("faces label list of at least " + std::to_string(prev) + " labels, it holds " +
                     std::to_string(labels_->size()));
  // Headroom: after clear() a resize to a few labels more than the capacity would reallocate
  // to exactly that size, and every new MB of labels costs 256 page faults again.
  if (labels.capacity() < static_cast<size_t>(total)) labels.reserve(static_cast<size_t>(total) * 5 / 4);
  labels.resize(static_cast<size_t>(total));
  labels_->read_labels(labels.data(), labels.size(), 0, n_points_);
  last_offset_ = prev;
  return n;
}

std::vector<Patch> read_boundary(const std::filesystem::path& path) {
  Scanner sc(path, 1 << 16);
  FoamHeader h = read_header(sc);
  check_class(sc, h, {"polyBoundaryMesh"}, "boundary");
  int64_t count = sc.read_int("the number of patches");
  sc.expect('(', "opening the list of patches");
  Dict d;
  if (parse_entries(sc, d) != DictEnd::close_paren) sc.fail("')' closing the list of patches");
  std::vector<Patch> out;
  for (const auto& e : d.entries) {
    if (!e.dict) sc.fail("a dictionary for patch '" + e.key + "'");
    Patch p;
    p.name = e.key;
    p.type = e.dict->word("type").value_or("");
    auto nf = e.dict->number("nFaces");
    auto sf = e.dict->number("startFace");
    if (p.type.empty() || !nf || !sf)
      throw FoamError(path.string() + ": patch '" + p.name + "': expected type, nFaces and startFace");
    p.n_faces = static_cast<int64_t>(*nf);
    p.start_face = static_cast<int64_t>(*sf);
    if (const DictEntry* g = e.dict->find("inGroups"))
      for (const Token& t : g->value)
        if ((t.kind == Token::word || t.kind == Token::string) && t.text.rfind("List<", 0) != 0) p.groups.push_back(t.text);
    // OpenFOAM adds a constraint type to the groups of its patches.
    static const char* const kConstraints[] = {"empty",     "symmetry",        "symmetryPlane", "wedge",
                                               "cyclic",    "cyclicAMI",       "cyclicACMI",    "cyclicSlip",
                                               "processor", "processorCyclic", "nonuniformTransformCyclic", "overset"};
    const bool constraint = std::find(std::begin(kConstraints), std::end(kConstraints), p.type) != std::end(kConstraints);
    if (constraint && std::find(p.groups.begin(), p.groups.end(), p.type) == p.groups.end()) p.groups.push_back(p.type);
    // Processor patches: which pieces they join (checked where they are needed).
    const auto mine = e.dict->number("myProcNo"), other = e.dict->number("neighbProcNo");
    if (mine && *mine >= 0 && *mine < 1e9) p.my_processor = static_cast<int>(*mine);
    if (other && *other >= 0 && *other < 1e9) p.neighbour_processor = static_cast<int>(*other);
    if (p.n_faces < 0 || p.start_face < 0)
      throw FoamError(path.string() + ": patch '" + p.name + "': expected non-negative nFaces and startFace");
    out.push_back(std::move(p));
  }
  if (static_cast<int64_t>(out.size()) != count)
    throw FoamError(path.string() + ": expected " + std::to_string(count) + " patches as its count says, found " +
                    std::to_string(out.size()));
  return out;
}

MeshInfo read_mesh_info(const std::filesystem::path& mesh_dir) {
  MeshInfo m;
  {
    ListFile points(find_file(mesh_dir, "points"), Elem::vector, {"vectorField"}, "points");
    m.n_points = points.list().size();
    m.scalar_bits = points.list().format().scalar_bytes * 8;
  }
  {
    FaceReader faces(find_file(mesh_dir, "faces"), m.n_points);
    m.n_faces = faces.size();
    m.format = faces.header().binary ? "binary" : "ascii";
    m.label_bits = faces.header().label_bytes * 8;
  }
  auto neighbour_path = find_file(mesh_dir, "neighbour");
  auto owner_path = find_file(mesh_dir, "owner");
  {
    ListFile nei(neighbour_path, Elem::label, {"labelList"}, "neighbour");
    m.n_internal_faces = nei.list().size();
  }
  {
    ListFile own(owner_path, Elem::label, {"labelList"}, "owner");
    if (own.list().size() != m.n_faces)
      throw FoamError(owner_path.string() + ": expected " + std::to_string(m.n_faces) +
                      " owner labels (one per face), found a list of " + std::to_string(own.list().size()));
    if (auto cells = note_value(own.header().note, "nCells:")) m.n_cells = *cells;
  }
  if (m.n_internal_faces > m.n_faces)
    throw FoamError(neighbour_path.string() + ": expected at most " + std::to_string(m.n_faces) +
                    " neighbour labels (the number of faces), found " + std::to_string(m.n_internal_faces));
  // Every cell has at least 4 faces and every face at most 2 cells.
  if (m.n_cells > m.n_faces / 2 + 1)
    throw FoamError(owner_path.string() + ": the note says nCells:" + std::to_string(m.n_cells) +
                    ", expected at most " + std::to_string(m.n_faces / 2 + 1) + " for " + std::to_string(m.n_faces) +
                    " faces");
  if (m.n_cells == 0 && m.n_faces > 0)
    m.n_cells = std::max(max_label_plus_one(owner_path, "owner"), max_label_plus_one(neighbour_path, "neighbour"));
  auto boundary_path = find_file(mesh_dir, "boundary");
  m.patches = read_boundary(boundary_path);
  for (const auto& p : m.patches)
    if (p.start_face + p.n_faces > m.n_faces)
      throw FoamError(boundary_path.string() + ": patch '" + p.name + "' spans faces [" + std::to_string(p.start_face) +
                      ", " + std::to_string(p.start_face + p.n_faces) + "), expected them within the " +
                      std::to_string(m.n_faces) + " faces");
  return m;
}

}  // namespace cfdtiles::foam
