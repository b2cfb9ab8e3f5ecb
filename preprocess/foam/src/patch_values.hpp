#pragma once
// The boundary values of a cell field, per patch of the mesh, as OpenFOAM's patch fields hold
// them when the field has just been read (what fvc::grad interpolates to the boundary faces):
//   zeroGradient                      the owner cell's value
//   symmetry, symmetryPlane, slip     the owner's value less its normal part (scalars: the owner's)
//   noSlip                            zero
//   empty patch                       no faces (no contribution)
//   processor patch                   its written `value` (what OpenFOAM interpolates with after
//                                     reading; a solver writes the neighbour cells' values), or
//                                     without one the neighbour cell's value (neighbouring piece)
//   any other type                    its written `value` (fixedValue, calculated, inletOutlet, ...)
// Patch dictionaries are matched to patches as OpenFOAM does: the patch name, then a patch group
// (inGroups; a constraint type is a group), then the last quoted pattern that matches.
// Cyclic, wedge and other transforming coupled patches are refused.
#include <filesystem>
#include <string>
#include <vector>

#include "cfdtiles/foam/case.hpp"

namespace cfdtiles::foam {

struct PatchValues {
  enum Rule { given, owner, reflect, zero, none, neighbour };
  Rule rule = given;
  std::string type;            // the patch field's type, for messages
  std::vector<double> values;  // given (and processor, when written): n_faces * components
};

// One entry per patch of `mesh`, in its order. FoamError naming the file and the patch when a
// patch has no dictionary, a type that needs a value has none, or a value has the wrong size.
std::vector<PatchValues> read_patch_values(const std::filesystem::path& field_file, const MeshInfo& mesh,
                                           int components);

}  // namespace cfdtiles::foam
