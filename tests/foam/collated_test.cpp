// Collated cases (processors<N>/ of decomposedBlockData files) written by the test from an
// uncollated decomposition, in each form OpenFOAM writes: the v1806..v2012 form (processor 0's
// block with its header, the others without), every block with its own header, the v2106+
// form (data.class in the container header, "// processorK" comments, a bare 0 for an empty
// block), the dictionary form (processorK List<char> N (...) ;), and processors<N>_<a>-<b>
// folders of I/O-rank groups. Each reads to the same centres, fields and mesh sizes as the
// processorN/ folders; damaged containers are refused naming the file and the block.
#include <gtest/gtest.h>

#include <fstream>
#include <glm/geometric.hpp>

#include "case_writer.hpp"
#include "cfdtiles/foam/case.hpp"
#include "test_files.hpp"

namespace cfdtiles::foam {
namespace {
namespace fs = std::filesystem;
using testing::TempDir;
using testing::Variant;

enum class Form { first_header, every_header, v2106, dictionary };

std::string read_all(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// The file without its FoamFile header (what OpenFOAM writes for the blocks after the first).
std::string without_header(const std::string& s) {
  const size_t h = s.find("FoamFile");
  if (h == std::string::npos) return s;
  return s.substr(s.find('}', h) + 1);
}

std::string class_of(const std::string& s) {
  const size_t c = s.find("class");
  const size_t b = s.find_first_not_of(' ', c + 5), e = s.find(';', c);
  return s.substr(b, e - b);
}

// One container: the files of processors [first, first + files.size()) as blocks.
std::string container(const std::vector<std::string>& files, int first, Form form, const std::string& object) {
  std::string out = "FoamFile\n{\n    version 2.0;\n    format binary;\n    class decomposedBlockData;\n";
  if (form == Form::v2106) {
    const bool binary =
        files[0].find("format binary") != std::string::npos || files[0].find("format      binary") != std::string::npos;
    out += "    data.format " + std::string(binary ? "binary" : "ascii") + ";\n    data.class " + class_of(files[0]) +
           ";\n";
  }
  out += "    object " + object + ";\n}\n";
  for (size_t i = 0; i < files.size(); ++i) {
    const int k = first + static_cast<int>(i);
    const std::string block = (i == 0 || form == Form::every_header) ? files[i] : without_header(files[i]);
    switch (form) {
      case Form::dictionary:
        out += "processor" + std::to_string(k) + " List<char> " + std::to_string(block.size()) + "(" + block + ");\n";
        break;
      case Form::v2106:
        out += "\n// processor" + std::to_string(k) + "\n" + std::to_string(block.size()) + "\n(" + block + ")\n";
        break;
      default:
        out += "\n\n// Processor" + std::to_string(k) + "\n" + std::to_string(block.size()) + "\n(" + block + ")";
    }
  }
  return out + "\n\n// ******** //\n";
}

// Writes <to>/<folder>/<rel> containers from <from>/processor<k>/<rel> for k in [first, last].
void collate(const fs::path& from, const fs::path& to, const std::string& folder, int first, int last, Form form) {
  for (const auto& e : fs::recursive_directory_iterator(from / ("processor" + std::to_string(first)))) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), from / ("processor" + std::to_string(first)));
    std::vector<std::string> files;
    for (int k = first; k <= last; ++k) files.push_back(read_all(from / ("processor" + std::to_string(k)) / rel));
    testing::write_file(to / folder / rel, container(files, first, form, rel.filename().string()));
  }
}

std::vector<glm::dvec3> centres_of(const Piece& p) {
  auto s = p.centres();
  std::vector<glm::dvec3> out, chunk;
  while (s->next(chunk, 7)) out.insert(out.end(), chunk.begin(), chunk.end());
  return out;
}

std::vector<double> values_of(const Piece& p, const std::string& name) {
  auto s = p.field("1", name);
  std::vector<double> out, chunk;
  while (s->next(chunk, 5)) out.insert(out.end(), chunk.begin(), chunk.end());
  return out;
}

// Three processors of a 3 x 2 x 6 block (layers k < 1, 1..2, 3..5: unequal, so that a count
// taken from processor 0's header would be wrong for the others), uncollated, in `v`'s format.
fs::path write_parts(const TempDir& dir, const Variant& v) {
  const int nx = 3, ny = 2, nz = 6;
  const int layers[] = {0, 1, 3, 6};
  for (int k = 0; k < 3; ++k)
    testing::write_case(dir / "parts" / ("processor" + std::to_string(k)),
                        testing::hex_block(nx, ny, nz, true, layers[k], layers[k + 1]), v, "1", nx * ny * layers[k]);
  return dir / "parts";
}

void expect_same_pieces(const Case& a, const Case& b) {
  ASSERT_EQ(a.piece_count(), b.piece_count());
  for (size_t i = 0; i < a.piece_count(); ++i) {
    const MeshInfo &ma = a.piece(i).mesh(), &mb = b.piece(i).mesh();
    EXPECT_EQ(ma.n_cells, mb.n_cells);
    EXPECT_EQ(ma.n_faces, mb.n_faces);
    EXPECT_EQ(ma.format, mb.format);
    EXPECT_EQ(ma.patches.size(), mb.patches.size());
    const auto ca = centres_of(a.piece(i)), cb = centres_of(b.piece(i));
    ASSERT_EQ(ca.size(), cb.size());
    for (size_t c = 0; c < ca.size(); ++c) EXPECT_EQ(ca[c], cb[c]) << "piece " << i << " cell " << c;
    EXPECT_EQ(values_of(a.piece(i), "p"), values_of(b.piece(i), "p"));
    EXPECT_EQ(values_of(a.piece(i), "U"), values_of(b.piece(i), "U"));
    EXPECT_EQ(a.piece(i).fields("1").size(), b.piece(i).fields("1").size());
  }
  EXPECT_EQ(a.times(), b.times());
  EXPECT_EQ(a.whole_mesh().mesh.n_cells, b.whole_mesh().mesh.n_cells);
}

TEST(Collated, EveryFormReadsAsTheProcessorFolders) {
  for (bool binary : {false, true}) {
    for (Form form : {Form::first_header, Form::every_header, Form::v2106, Form::dictionary}) {
      SCOPED_TRACE(std::string(binary ? "binary" : "ascii") + " form " + std::to_string(static_cast<int>(form)));
      TempDir dir;
      Variant v;
      v.binary = binary;
      const fs::path parts = write_parts(dir, v);
      collate(parts, dir / "collated", "processors3", 0, 2, form);
      const Case a = Case::open(parts), b = Case::open(dir / "collated");
      EXPECT_TRUE(b.decomposed());
      EXPECT_TRUE(b.collated());
      EXPECT_FALSE(a.collated());
      expect_same_pieces(a, b);
      EXPECT_EQ(b.piece(1).root(), dir / "collated" / "processors3" / "processor1");
      EXPECT_EQ(on_disk(b.piece(1).root() / "1" / "p"), dir / "collated" / "processors3" / "1" / "p");
      // A piece's bytes are its blocks, not the containers.
      EXPECT_EQ(stored_bytes(b.piece(0).root() / "1" / "p"), read_all(parts / "processor0" / "1" / "p").size());
    }
  }
}

TEST(Collated, GroupFoldersOfIoRanks) {
  TempDir dir;
  Variant v;
  v.binary = true;
  const fs::path parts = write_parts(dir, v);
  collate(parts, dir / "grouped", "processors3_0-1", 0, 1, Form::first_header);
  collate(parts, dir / "grouped", "processors3_2-2", 2, 2, Form::first_header);
  const Case b = Case::open(dir / "grouped");
  EXPECT_EQ(b.piece(2).root(), dir / "grouped" / "processors3_2-2" / "processor2");
  expect_same_pieces(Case::open(parts), b);
  // A group missing: named with the processor it should hold.
  fs::remove_all(dir / "grouped" / "processors3_2-2");
  try {
    Case::open(dir / "grouped");
    FAIL() << "a collated case without processor 2 opened";
  } catch (const FoamError& e) {
    EXPECT_NE(std::string(e.what()).find("no collated folder holds processor 2 of 3"), std::string::npos) << e.what();
  }
}

// The message of the first FoamError that reading every piece's mesh, centres and p throws.
std::string reading_error(const fs::path& c) {
  try {
    const Case k = Case::open(c);
    for (size_t i = 0; i < k.piece_count(); ++i) {
      centres_of(k.piece(i));
      values_of(k.piece(i), "p");
    }
  } catch (const FoamError& e) {
    return e.what();
  }
  return "";
}

TEST(Collated, DamagedContainersAreRefusedNamingFileAndBlock) {
  TempDir dir;
  Variant v;
  v.binary = true;
  const fs::path parts = write_parts(dir, v);
  const fs::path c = dir / "collated", faces = c / "processors3" / "constant" / "polyMesh" / "faces";
  collate(parts, c, "processors3", 0, 2, Form::first_header);
  const std::string good = read_all(faces);
  // Cut in processor 1's block.
  const size_t second = good.find("// Processor1");
  testing::write_file(faces, good.substr(0, second + 40));
  std::string m = reading_error(c);
  EXPECT_NE(m.find(faces.string()), std::string::npos) << m;
  EXPECT_NE(m.find("the block of processor 1"), std::string::npos) << m;
  EXPECT_NE(m.find("truncated"), std::string::npos) << m;
  // A byte count one too small: the block does not end with ')'.
  std::string bad = good;
  const size_t count_at = bad.find('\n', second) + 1;
  const size_t count_end = bad.find('\n', count_at);
  const long n = std::stol(bad.substr(count_at, count_end - count_at));
  bad.replace(count_at, count_end - count_at, std::to_string(n - 1));
  testing::write_file(faces, bad);
  m = reading_error(c);
  EXPECT_NE(m.find(faces.string()), std::string::npos) << m;
  EXPECT_NE(m.find("expected ')' closing the block of processor 1"), std::string::npos) << m;
  // Only two blocks where three processors are expected.
  testing::write_file(faces, good.substr(0, good.find("// Processor2")));
  m = reading_error(c);
  EXPECT_NE(m.find(faces.string() + ": holds the blocks of 2 processors, expected one for processor 2"),
            std::string::npos)
      << m;
  // Not a container at all.
  testing::write_file(faces, read_all(parts / "processor0" / "constant" / "polyMesh" / "faces"));
  m = reading_error(c);
  EXPECT_NE(m.find(faces.string() + ": class 'faceCompactList', expected decomposedBlockData"), std::string::npos) << m;
  // Damage inside a block's content: the reader's message names the container and the block.
  bad = good;
  const size_t in_block2 = bad.find("// Processor2");
  const size_t open2 = bad.find('(', in_block2);
  bad.replace(open2 + 1, 4, "junk");  // the first bytes of the offsets list's count
  testing::write_file(faces, bad);
  m = reading_error(c);
  EXPECT_NE(m.find(faces.string()), std::string::npos) << m;
  EXPECT_NE(m.find("processor 2"), std::string::npos) << m;
  testing::write_file(faces, good);
  EXPECT_EQ(reading_error(c), "");
}

}  // namespace
}  // namespace cfdtiles::foam
