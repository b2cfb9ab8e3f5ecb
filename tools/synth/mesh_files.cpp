// constant/polyMesh: points, faces, owner, neighbour, boundary.
#include <string>

#include "case_files.hpp"

namespace cfdtiles::synth {
namespace {

constexpr const char* kMeshLocation = "constant/polyMesh";

std::string mesh_note(const SubMesh& m) {
  return "nPoints:" + std::to_string(m.points()) + "  nCells:" + std::to_string(m.cells()) +
         "  nFaces:" + std::to_string(m.faces()) + "  nInternalFaces:" + std::to_string(m.internal_faces());
}

}  // namespace

uint64_t write_points(const SubMesh& m, const fs::path& mesh_dir, const FoamFormat& fmt) {
  OutFile out(mesh_dir / "points", fmt);
  write_header(out, "vectorField", kMeshLocation, "points");
  out.put("\n");
  out.begin_list(m.points());
  m.for_each_point([&](double x, double y, double z) { out.vector(x, y, z); });
  out.end_list();
  write_footer(out);
  return out.close();
}

uint64_t write_faces(const SubMesh& m, const fs::path& mesh_dir, const FoamFormat& fmt) {
  OutFile out(mesh_dir / "faces", fmt);
  write_header(out, fmt.binary ? "faceCompactList" : "faceList", kMeshLocation, "faces");
  out.put("\n");
  if (fmt.binary) {
    // faceCompactList: nFaces+1 offsets, then the flat point labels, generated twice rather than stored.
    out.begin_list(m.faces() + 1);
    int64_t offset = 0;
    out.label(0);
    m.for_each_face([&](const Face& f) { out.label(offset += f.size); });
    out.end_list();
    out.put("\n");
    out.begin_list(offset);
    m.for_each_face([&](const Face& f) {
      for (int q = 0; q < f.size; ++q) out.label(m.point_id(f.points[q]));
    });
    out.end_list();
  } else {
    out.begin_list(m.faces());
    m.for_each_face([&](const Face& f) {
      out.label_ascii(f.size);
      for (int q = 0; q < f.size; ++q) {
        out.put(q == 0 ? "(" : " ");
        out.label_ascii(m.point_id(f.points[q]));
      }
      out.put(")\n");
    });
    out.end_list();
  }
  write_footer(out);
  return out.close();
}

uint64_t write_owner_neighbour(const SubMesh& m, const fs::path& mesh_dir, const FoamFormat& fmt) {
  // One pass over the internal faces feeds both files.
  OutFile owner(mesh_dir / "owner", fmt), neighbour(mesh_dir / "neighbour", fmt);
  const std::string note = mesh_note(m);
  write_header(owner, "labelList", kMeshLocation, "owner", note);
  write_header(neighbour, "labelList", kMeshLocation, "neighbour", note);
  owner.put("\n");
  neighbour.put("\n");
  owner.begin_list(m.faces());
  neighbour.begin_list(m.internal_faces());
  m.for_each_internal_face([&](const Face& f) {
    owner.label(f.owner);
    neighbour.label(f.neighbour);
  });
  for (const Patch& p : m.patches())
    for (const Face& f : p.faces) owner.label(f.owner);
  owner.end_list();
  neighbour.end_list();
  write_footer(owner);
  write_footer(neighbour);
  return owner.close() + neighbour.close();
}

uint64_t write_boundary(const SubMesh& m, const fs::path& mesh_dir, const FoamFormat& fmt) {
  // The boundary dictionary is text in both formats (OpenFOAM writes it so, under a binary header).
  OutFile out(mesh_dir / "boundary", fmt);
  write_header(out, "polyBoundaryMesh", kMeshLocation, "boundary");
  out.put("\n");
  out.label_ascii(static_cast<int64_t>(m.patches().size()));
  out.put("\n(\n");
  int64_t start = m.internal_faces();
  for (const Patch& p : m.patches()) {
    std::string s = "    " + p.name + "\n    {\n        type            " + p.type + ";\n";
    if (p.type != "patch") s += "        inGroups        1(" + p.type + ");\n";
    s += "        nFaces          " + std::to_string(p.faces.size()) + ";\n";
    s += "        startFace       " + std::to_string(start) + ";\n";
    if (p.type == "processor") {
      s += "        matchTolerance  0.0001;\n        transform       unknown;\n";
      s += "        myProcNo        " + std::to_string(m.proc()) + ";\n";
      s += "        neighbProcNo    " + std::to_string(p.neighbour_proc) + ";\n";
    }
    s += "    }\n";
    out.put(s);
    start += static_cast<int64_t>(p.faces.size());
  }
  out.put(")");
  write_footer(out);
  return out.close();
}

}  // namespace cfdtiles::synth
