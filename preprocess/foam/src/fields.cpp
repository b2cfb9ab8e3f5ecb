#include "fields.hpp"

#include <algorithm>
#include <map>

#include "dict_parse.hpp"

namespace cfdtiles::foam {
namespace {

// The header, the entries before internalField and the start of internalField's value.
struct FieldHead {
  std::unique_ptr<Scanner> sc;
  FoamHeader header;
  Dict dict;
  FieldInfo info;
  Elem elem = Elem::scalar;
  std::vector<double> uniform_value;  // uniform: one value (components doubles)
};

std::vector<double> parse_dimensions(Scanner& sc, const Dict& d) {
  const DictEntry* e = d.find("dimensions");
  if (!e) sc.fail("a dimensions entry before internalField");
  if (!e->unevaluated.empty()) sc.fail("dimensions that are written out, found " + e->unevaluated);
  std::vector<double> dims;
  for (const Token& t : e->value) {
    if (t.is('[') || t.is(']')) continue;
    if (t.kind != Token::number)
      sc.fail("dimensions as 7 SI exponents [kg m s K mol A cd] (line " + std::to_string(t.line) + "), found " +
              t.describe());
    dims.push_back(t.value);
  }
  if (dims.size() != 5 && dims.size() != 7)
    sc.fail("dimensions with 5 or 7 exponents, found " + std::to_string(dims.size()));
  dims.resize(7, 0.0);
  return dims;
}

const char* where_text(FieldClass::Where w) {
  return w == FieldClass::points ? "values on the mesh points" : "values on the faces";
}

// `uniform VALUE;` (VALUE a number or `(...)`, possibly through a $variable). Returns why it
// cannot be read when it needs OpenFOAM to evaluate it, else an empty string.
std::string read_uniform(Scanner& sc, FieldHead& h) {
  std::vector<Token> value;
  std::string unevaluated;
  read_value(sc, h.dict, value, unevaluated);
  if (!unevaluated.empty()) return "internalField is " + unevaluated + " (needs OpenFOAM to evaluate)";
  std::vector<double> nums;
  for (const Token& t : value) {
    if (t.is('(') || t.is(')')) continue;
    if (t.kind != Token::number) sc.fail("a number in the uniform internalField, found " + t.describe());
    nums.push_back(t.value);
  }
  const int comps = components(h.elem);
  if (static_cast<int>(nums.size()) != comps)
    sc.fail("a uniform internalField of " + std::to_string(comps) + " component(s), found " +
            std::to_string(nums.size()));
  h.uniform_value = std::move(nums);
  return {};
}

FieldHead open_head(const std::filesystem::path& file) {
  FieldHead h;
  h.sc = std::make_unique<Scanner>(file);
  Scanner& sc = *h.sc;
  h.header = read_header(sc);
  h.info.file = file;
  h.info.cls = h.header.cls;
  // The file name is the field's name (OpenFOAM keeps `object` equal to it).
  h.info.name = file.extension() == ".gz" ? file.stem().string() : file.filename().string();
  const auto cls = parse_field_class(h.info.cls);
  if (!cls)
    throw FoamError(file.string() + ": unknown class '" + h.info.cls +
                    "' for a field (expected a volScalarField, volVectorField, volSymmTensorField, volTensorField "
                    "or another OpenFOAM field class)");
  h.elem = cls->elem;
  h.info.components = components(cls->elem);
  if (parse_entries(sc, h.dict, "internalField") != DictEnd::stop_key) sc.fail("an internalField entry");
  h.info.dimensions = parse_dimensions(sc, h.dict);
  if (cls->where != FieldClass::cells) {
    h.info.unreadable = std::string(where_text(cls->where)) + " (" + h.info.cls + "): only cell fields (vol...Field) can be built";
    return h;
  }
  Token kind = sc.next();
  if (kind.is_word("uniform")) {
    h.info.uniform = true;
    h.info.unreadable = read_uniform(sc, h);
  } else if (kind.kind == Token::word && needs_openfoam(kind.text)) {
    h.info.unreadable = "internalField is " + kind.text + " at " + file.string() + ":" + std::to_string(kind.line) +
                        " (needs OpenFOAM to evaluate)";
  } else if (!kind.is_word("nonuniform")) {
    sc.fail("uniform or nonuniform after internalField, found " + kind.describe());
  }
  return h;
}

class FieldStreamImpl : public FieldStream {
 public:
  FieldStreamImpl(FieldHead head, int64_t n_cells) : head_(std::move(head)), n_cells_(n_cells) {
    if (!head_.info.readable()) throw FoamError(head_.info.file.string() + ": cannot be read: " + head_.info.unreadable);
    if (head_.info.uniform) return;
    Scanner& sc = *head_.sc;
    Token type = sc.next();
    const std::string want = std::string("List<") + elem_name(head_.elem) + ">";
    if (!type.is_word(want.c_str())) sc.fail(want + " after nonuniform, found " + type.describe());
    list_.emplace(sc, head_.header, head_.elem, "internalField");
    if (list_->size() != n_cells_)
      sc.fail("an internalField of " + std::to_string(n_cells_) +
              " values (one per cell of the mesh), found a list of " + std::to_string(list_->size()));
  }

  bool next(std::vector<double>& out, size_t max_cells) override {
    const size_t comps = static_cast<size_t>(head_.info.components);
    if (done_ == n_cells_) {
      out.clear();
      if (list_ && !closed_) {
        list_->finish();
        head_.sc->expect(';', "ending the internalField entry");
        closed_ = true;
      }
      return false;
    }
    size_t n =
        static_cast<size_t>(std::min<int64_t>(static_cast<int64_t>(std::max<size_t>(1, max_cells)), n_cells_ - done_));
    out.resize(n * comps);  // not cleared first: that would zero-fill it for every chunk
    if (list_) {
      list_->read_scalars(out.data(), n);
    } else {
      for (size_t i = 0; i < n; ++i)
        for (size_t k = 0; k < comps; ++k) out[i * comps + k] = head_.uniform_value[k];
    }
    first_ = done_;
    done_ += static_cast<int64_t>(n);
    return true;
  }
  int64_t first_cell() const override { return first_; }
  const FieldInfo& info() const override { return head_.info; }

 private:
  FieldHead head_;
  int64_t n_cells_;
  std::optional<ListReader> list_;
  int64_t done_ = 0;
  int64_t first_ = 0;
  bool closed_ = false;
};

}  // namespace

std::optional<FieldClass> parse_field_class(const std::string& cls) {
  static const std::pair<const char*, FieldClass::Where> kWhere[] = {
      {"vol", FieldClass::cells}, {"point", FieldClass::points}, {"surface", FieldClass::faces}};
  static const std::pair<const char*, Elem> kType[] = {{"ScalarField", Elem::scalar},
                                                       {"VectorField", Elem::vector},
                                                       {"SphericalTensorField", Elem::sph_tensor},
                                                       {"SymmTensorField", Elem::symm_tensor},
                                                       {"TensorField", Elem::tensor}};
  for (const auto& [prefix, where] : kWhere) {
    const std::string p(prefix);
    if (cls.compare(0, p.size(), p) != 0) continue;
    for (const auto& [suffix, elem] : kType)
      if (cls.substr(p.size()) == suffix) return FieldClass{where, elem};
  }
  return std::nullopt;
}

FieldInfo read_field_info(const std::filesystem::path& file) { return open_head(file).info; }

std::vector<FieldInfo> list_fields(const std::filesystem::path& time_dir) {
  std::map<std::string, std::filesystem::path> files;  // name -> file (plain wins over .gz)
  std::error_code ec;
  // A time folder of a collated piece lists the container files; each is opened as the block.
  for (const auto& e : std::filesystem::directory_iterator(on_disk(time_dir), ec)) {
    if (!e.is_regular_file(ec)) continue;
    std::filesystem::path p = time_dir / e.path().filename();
    std::string name = p.filename().string();
    bool gz = p.extension() == ".gz";
    if (gz) name = p.stem().string();
    auto it = files.find(name);
    if (it == files.end() || (it->second.extension() == ".gz" && !gz)) files[name] = p;
  }
  std::vector<FieldInfo> out;
  for (const auto& [name, path] : files) {
    // Peek at the header first so that files of other classes cost (almost) nothing.
    Scanner sc(path, 1 << 16);
    FoamHeader h;
    try {
      h = read_header(sc);
    } catch (const FoamError&) {
      continue;  // not an OpenFOAM file
    }
    if (!parse_field_class(h.cls)) continue;
    // A broken field is listed with what is wrong (and cannot be built); the others still are.
    try {
      out.push_back(read_field_info(path));
    } catch (const FoamError& e) {
      FieldInfo bad;
      bad.name = name;
      bad.cls = h.cls;
      bad.file = path;
      bad.components = components(parse_field_class(h.cls)->elem);
      bad.unreadable = e.what();
      out.push_back(std::move(bad));
    }
  }
  return out;
}

std::unique_ptr<FieldStream> open_field(const std::filesystem::path& file, int64_t n_cells) {
  return std::make_unique<FieldStreamImpl>(open_head(file), n_cells);
}

}  // namespace cfdtiles::foam
