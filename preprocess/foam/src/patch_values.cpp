#include "patch_values.hpp"

#include <algorithm>
#include <map>

#include "dict_parse.hpp"
#include "fields.hpp"
#include "lists.hpp"

namespace cfdtiles::foam {
namespace {

// A value list captured by the parse hook: entry.value becomes `nonuniform <index>`.
struct CapturedLists {
  std::vector<std::vector<double>> lists;
  std::vector<int64_t> sizes;
};

Elem elem_of_list_type(Scanner& sc, const Token& type) {
  static const std::pair<const char*, Elem> kTypes[] = {{"List<scalar>", Elem::scalar},
                                                        {"List<vector>", Elem::vector},
                                                        {"List<sphericalTensor>", Elem::sph_tensor},
                                                        {"List<symmTensor>", Elem::symm_tensor},
                                                        {"List<tensor>", Elem::tensor},
                                                        {"List<label>", Elem::label}};
  for (const auto& [name, elem] : kTypes)
    if (type.is_word(name)) return elem;
  sc.fail("List<scalar>, List<vector> or another list type after nonuniform, found " + type.describe());
}

// Patches of this size hold their values in memory: a value list with a count beyond it is
// corrupt (a real patch has at most as many faces as the mesh).
constexpr int64_t kMaxListValues = int64_t{1} << 31;

NonuniformHook capture_values(const FoamHeader& header, int components, CapturedLists& out) {
  return [&header, components, &out](Scanner& sc, DictEntry& entry) {
    // `nonuniform List<vector> N(...)`; an empty list may be written `nonuniform 0;` or
    // `nonuniform 0()` (no type: the field's own).
    Token type = sc.next();
    if (type.kind == Token::number && type.value == 0) {
      if (sc.peek() == '(') {
        sc.next();
        sc.expect(')', "closing the empty list");
      }
      sc.expect(';', "ending the nonuniform value");
      if (entry.key == "value") {
        entry.value = {Token{Token::word, "nonuniform", 0, type.line}, Token{Token::number, "", static_cast<double>(out.lists.size()), type.line}};
        out.lists.emplace_back();
        out.sizes.push_back(0);
      }
      return;
    }
    const Elem elem = elem_of_list_type(sc, type);
    ListReader list(sc, header, elem, "nonuniform list");
    const bool keep = entry.key == "value" && elem != Elem::label && foam::components(elem) == components;
    if (!keep || list.size() > kMaxListValues) {
      list.skip(static_cast<size_t>(list.remaining()));
    } else {
      std::vector<double> values(static_cast<size_t>(list.size()) * static_cast<size_t>(components));
      constexpr size_t kChunk = 1 << 14;
      for (size_t done = 0; done < static_cast<size_t>(list.size());) {
        const size_t n = std::min(kChunk, static_cast<size_t>(list.size()) - done);
        list.read_scalars(values.data() + done * static_cast<size_t>(components), n);
        done += n;
      }
      Token index;
      index.kind = Token::number;
      index.value = static_cast<double>(out.lists.size());
      Token word;
      word.kind = Token::word;
      word.text = "nonuniform";
      entry.value = {word, index};
      out.lists.push_back(std::move(values));
      out.sizes.push_back(list.size());
    }
    list.finish();
    sc.expect(';', "ending the nonuniform value");
  };
}

// The patch dictionary OpenFOAM would use for `patch` (GeometricBoundaryField::readField).
const Dict* dict_for(const Dict& bf, const Patch& patch) {
  for (auto it = bf.entries.rbegin(); it != bf.entries.rend(); ++it)
    if (it->dict && !it->pattern && it->key == patch.name) return it->dict.get();
  for (auto it = bf.entries.rbegin(); it != bf.entries.rend(); ++it)
    if (it->dict && !it->pattern && std::find(patch.groups.begin(), patch.groups.end(), it->key) != patch.groups.end())
      return it->dict.get();
  for (auto it = bf.entries.rbegin(); it != bf.entries.rend(); ++it)
    if (it->dict && it->pattern && pattern_matches(it->key, patch.name)) return it->dict.get();
  return nullptr;
}

// The numbers of a `uniform` value (a scalar or `( ... )`).
std::vector<double> uniform_numbers(const std::vector<Token>& value) {
  std::vector<double> out;
  for (size_t i = 1; i < value.size(); ++i) {
    if (value[i].is('(') || value[i].is(')')) continue;
    if (value[i].kind != Token::number) return {};
    out.push_back(value[i].value);
  }
  return out;
}

std::vector<double> given_values(const std::filesystem::path& file, const Patch& patch, const std::string& type,
                                 const DictEntry* value, int components, CapturedLists& lists) {
  const std::string where = file.string() + ": patch '" + patch.name + "' (type " + type + ")";
  if (!value) throw FoamError(where + ": no value entry (this patch type needs one)");
  if (!value->unevaluated.empty())
    throw FoamError(where + ": its value is " + value->unevaluated +
                    (value->unevaluated[0] == '#' ? " (needs OpenFOAM to evaluate)" : ""));
  const auto& v = value->value;
  const size_t n = static_cast<size_t>(patch.n_faces), comps = static_cast<size_t>(components);
  if (!v.empty() && v[0].is_word("uniform")) {
    const std::vector<double> one = uniform_numbers(v);
    if (one.size() != comps)
      throw FoamError(where + ": expected a uniform value of " + std::to_string(comps) + " component(s)");
    std::vector<double> out(n * comps);
    for (size_t f = 0; f < n; ++f) std::copy(one.begin(), one.end(), out.begin() + static_cast<std::ptrdiff_t>(f * comps));
    return out;
  }
  if (v.size() == 2 && v[0].is_word("nonuniform") && v[1].kind == Token::number) {
    const auto k = static_cast<size_t>(v[1].value);
    if (lists.sizes[k] != patch.n_faces)
      throw FoamError(where + ": expected a value list of " + std::to_string(n) + " (one per face), found " +
                      std::to_string(lists.sizes[k]));
    return std::move(lists.lists[k]);
  }
  throw FoamError(where + ": expected its value as uniform or nonuniform List<...> of " + std::to_string(comps) +
                  " component(s) per face");
}

PatchValues rule_for(const std::filesystem::path& file, const Patch& patch, const Dict* d, int components,
                     CapturedLists& lists) {
  PatchValues pv;
  if (patch.type == "empty") {
    pv.rule = PatchValues::none;
    pv.type = "empty";
    return pv;
  }
  if (patch.type == "processor") {
    // OpenFOAM interpolates with the processor patch's stored value, which is the written one
    // until the boundary conditions are next evaluated (postProcess does not): a solver writes
    // the neighbour's cell values there, other writers may not.
    pv.rule = PatchValues::neighbour;
    pv.type = "processor";
    if (d && d->find("value")) pv.values = given_values(file, patch, pv.type, d->find("value"), components, lists);
    return pv;
  }
  static const char* const kRefused[] = {"cyclic",     "cyclicAMI", "cyclicACMI",      "cyclicSlip",
                                         "wedge",      "overset",   "processorCyclic", "nonuniformTransformCyclic"};
  if (std::find(std::begin(kRefused), std::end(kRefused), patch.type) != std::end(kRefused))
    throw FoamError(file.string() + ": patch '" + patch.name + "' is a " + patch.type +
                    " patch; derived quantities are computed with processor, empty and non-coupled patches only");
  if (!d) throw FoamError(file.string() + ": no boundaryField entry for patch '" + patch.name + "'");
  pv.type = d->word("type").value_or("");
  if (pv.type.empty()) throw FoamError(file.string() + ": patch '" + patch.name + "' has no type");
  if (pv.type == "zeroGradient") {
    pv.rule = PatchValues::owner;
  } else if (pv.type == "symmetry" || pv.type == "symmetryPlane" || pv.type == "slip") {
    pv.rule = components == 1 ? PatchValues::owner : PatchValues::reflect;
  } else if (pv.type == "noSlip") {
    pv.rule = PatchValues::zero;
  } else if (pv.type == "empty") {
    pv.rule = PatchValues::none;
  } else {
    pv.rule = PatchValues::given;
    pv.values = given_values(file, patch, pv.type, d->find("value"), components, lists);
  }
  return pv;
}

}  // namespace

std::vector<PatchValues> read_patch_values(const std::filesystem::path& field_file, const MeshInfo& mesh,
                                           int components) {
  Scanner sc(field_file);
  const FoamHeader header = read_header(sc);
  Dict top;
  if (parse_entries(sc, top, "internalField") != DictEnd::stop_key) sc.fail("an internalField entry");
  // internalField: kept when uniform (patches say `value $internalField;`), skipped otherwise.
  DictEntry internal;
  internal.key = "internalField";
  Token kind = sc.next();
  if (kind.is_word("uniform")) {
    internal.value.push_back(kind);
    read_value(sc, top, internal.value, internal.unevaluated);
  } else if (kind.is_word("nonuniform")) {
    const Elem elem = elem_of_list_type(sc, sc.next());
    ListReader list(sc, header, elem, "internalField");
    list.skip(static_cast<size_t>(list.remaining()));
    list.finish();
    sc.expect(';', "ending the internalField entry");
    internal.unevaluated = "the nonuniform internalField (a list of cell values, not patch values)";
  } else if (kind.kind == Token::word && needs_openfoam(kind.text)) {
    skip_argument(sc);
    if (sc.peek() == ';') sc.next();
    internal.unevaluated = kind.text + " at " + field_file.string() + ":" + std::to_string(kind.line);
  } else {
    sc.fail("uniform or nonuniform after internalField, found " + kind.describe());
  }
  top.set(std::move(internal));
  CapturedLists lists;
  const NonuniformHook hook = capture_values(header, components, lists);
  if (parse_entries(sc, top, nullptr, 0, &hook) != DictEnd::eof) sc.fail("the end of the file after boundaryField");
  const DictEntry* bf = top.find("boundaryField");
  if (!bf || !bf->dict) throw FoamError(field_file.string() + ": no boundaryField dictionary");
  std::vector<PatchValues> out;
  for (const Patch& patch : mesh.patches) out.push_back(rule_for(field_file, patch, dict_for(*bf->dict, patch), components, lists));
  return out;
}

}  // namespace cfdtiles::foam
