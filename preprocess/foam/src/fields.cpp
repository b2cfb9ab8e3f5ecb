#include "fields.hpp"

#include <algorithm>
#include <map>

#include "dict.hpp"
#include "lists.hpp"

namespace cfdtiles::foam {
namespace {

// The header, the entries before internalField and the start of internalField's value.
struct FieldHead {
  std::unique_ptr<Scanner> sc;
  FoamHeader header;
  Dict dict;
  FieldInfo info;
};

std::vector<double> parse_dimensions(Scanner& sc, const Dict& d) {
  const DictEntry* e = d.find("dimensions");
  if (!e) sc.fail("a dimensions entry before internalField");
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

FieldHead open_head(const std::filesystem::path& file) {
  FieldHead h;
  h.sc = std::make_unique<Scanner>(file);
  Scanner& sc = *h.sc;
  h.header = read_header(sc);
  h.info.file = file;
  h.info.cls = h.header.cls;
  // The file name is the field's name (OpenFOAM keeps `object` equal to it).
  h.info.name = file.extension() == ".gz" ? file.stem().string() : file.filename().string();
  if (h.info.cls == "volScalarField") {
    h.info.components = 1;
  } else if (h.info.cls == "volVectorField") {
    h.info.components = 3;
  } else {
    throw FoamError(file.string() + ": unknown class '" + h.info.cls +
                    "' for a field (expected volScalarField or volVectorField)");
  }
  if (parse_entries(sc, h.dict, "internalField") != DictEnd::stop_key) sc.fail("an internalField entry");
  h.info.dimensions = parse_dimensions(sc, h.dict);
  Token kind = sc.next();
  if (kind.is_word("uniform")) {
    h.info.uniform = true;
  } else if (!kind.is_word("nonuniform")) {
    sc.fail("uniform or nonuniform after internalField, found " + kind.describe());
  }
  return h;
}

class FieldStreamImpl : public FieldStream {
 public:
  FieldStreamImpl(FieldHead head, int64_t n_cells) : head_(std::move(head)), n_cells_(n_cells) {
    Scanner& sc = *head_.sc;
    const int comps = head_.info.components;
    if (head_.info.uniform) {
      read_uniform(sc, comps);
      return;
    }
    Token type = sc.next();
    const char* want = comps == 1 ? "List<scalar>" : "List<vector>";
    if (!type.is_word(want)) sc.fail(std::string(want) + " after nonuniform, found " + type.describe());
    list_.emplace(sc, head_.header, comps == 1 ? Elem::scalar : Elem::vector, "internalField");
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
        for (size_t k = 0; k < comps; ++k) out[i * comps + k] = uniform_[k];
    }
    first_ = done_;
    done_ += static_cast<int64_t>(n);
    return true;
  }
  int64_t first_cell() const override { return first_; }
  const FieldInfo& info() const override { return head_.info; }

 private:
  void read_uniform(Scanner& sc, int comps) {
    std::vector<Token> value;
    for (;;) {
      Token t = sc.next();
      if (t.kind == Token::eof) sc.fail("';' ending the internalField entry");
      if (t.is(';')) break;
      if (t.kind == Token::word && t.text.size() > 1 && t.text[0] == '$') {
        const DictEntry* e = head_.dict.lookup(t.text.substr(1));
        if (!e || e->dict) sc.fail("a definition of '" + t.text + "' before internalField");
        value.insert(value.end(), e->value.begin(), e->value.end());
        continue;
      }
      value.push_back(std::move(t));
    }
    std::vector<double> nums;
    for (const Token& t : value) {
      if (t.is('(') || t.is(')')) continue;
      if (t.kind != Token::number) sc.fail("a number in the uniform internalField, found " + t.describe());
      nums.push_back(t.value);
    }
    if (static_cast<int>(nums.size()) != comps)
      sc.fail("a uniform internalField of " + std::to_string(comps) + " component(s), found " +
              std::to_string(nums.size()));
    for (int k = 0; k < comps; ++k) uniform_[k] = nums[static_cast<size_t>(k)];
  }

  FieldHead head_;
  int64_t n_cells_;
  std::optional<ListReader> list_;
  double uniform_[3] = {0, 0, 0};
  int64_t done_ = 0;
  int64_t first_ = 0;
  bool closed_ = false;
};

}  // namespace

FieldInfo read_field_info(const std::filesystem::path& file) { return open_head(file).info; }

std::vector<FieldInfo> list_fields(const std::filesystem::path& time_dir) {
  std::map<std::string, std::filesystem::path> files;  // name -> file (plain wins over .gz)
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(time_dir, ec)) {
    if (!e.is_regular_file(ec)) continue;
    std::filesystem::path p = e.path();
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
    if (h.cls != "volScalarField" && h.cls != "volVectorField") continue;
    out.push_back(read_field_info(path));
  }
  return out;
}

std::unique_ptr<FieldStream> open_field(const std::filesystem::path& file, int64_t n_cells) {
  return std::make_unique<FieldStreamImpl>(open_head(file), n_cells);
}

}  // namespace cfdtiles::foam
