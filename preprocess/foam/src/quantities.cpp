// Quantity names (see quantities.hpp) resolved against a case's fields and gradient schemes.
#include "cfdtiles/foam/quantities.hpp"

#include <algorithm>
#include <array>

#include "derived_taps.hpp"
#include "fields.hpp"

namespace cfdtiles::foam {
namespace {

const std::vector<std::string>& component_names(const std::string& type) {
  static const std::vector<std::string> none, vec{"x", "y", "z"}, sph{"ii"},
      symm{"xx", "xy", "xz", "yy", "yz", "zz"}, ten{"xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"};
  if (type == "vector") return vec;
  if (type == "sphericalTensor") return sph;
  if (type == "symmTensor") return symm;
  if (type == "tensor") return ten;
  return none;
}


std::string joined(const std::vector<std::string>& v, const std::string& prefix = "") {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : ", ") + prefix + s;
  return out;
}

// "Q(U)" -> "U" for head "Q"; nullopt when text is not head(...).
std::optional<std::string> argument_of(const std::string& text, const std::string& head) {
  if (text.size() <= head.size() + 2 || text.compare(0, head.size() + 1, head + "(") != 0 || text.back() != ')')
    return std::nullopt;
  return text.substr(head.size() + 1, text.size() - head.size() - 2);
}

class Resolver {
 public:
  Resolver(const Case& c, const std::string& time, const QuantityOptions& opt) : c_(c), time_(time), opt_(opt) {
    fields_ = c.fields(time);
  }

  QuantityDef resolve(const std::string& text) {
    if (const FieldInfo* f = field(text)) return whole_field(text, *f);
    if (auto inner = argument_of(text, "mag")) {
      QuantityDef d = component_or_base(*inner, text);
      if (d.magnitude) fail(text, "mag() of a magnitude");
      d.name = text;
      d.magnitude = true;
      d.components = 1;
      return d;
    }
    QuantityDef d = component_or_base(text, text);
    if (d.component < 0 && d.value_components != 1 && d.value_components != 3)
      fail(text, "it is a " + d.value_type + " (" + std::to_string(d.value_components) +
                     " components): build one of its components (" + joined(component_names(d.value_type), text + ".") +
                     ") or its magnitude mag(" + text + ")");
    return d;
  }

 private:
  [[noreturn]] void fail(const std::string& text, const std::string& why) const {
    throw FoamError(c_.dir().string() + ": quantity '" + text + "' at time " + time_ + ": " + why);
  }

  const FieldInfo* field(const std::string& name) const {
    auto it = std::find_if(fields_.begin(), fields_.end(), [&](const FieldInfo& f) { return f.name == name; });
    return it == fields_.end() ? nullptr : &*it;
  }

  // A readable cell field, or the reason it cannot be built.
  const FieldInfo& readable_field(const std::string& text, const std::string& name) const {
    const FieldInfo* f = field(name);
    if (!f) {
      std::string list;
      for (const auto& g : fields_)
        if (g.readable()) list += (list.empty() ? "" : ", ") + g.name;
      fail(text, "unknown field '" + name + "'; available: " + (list.empty() ? "none" : list) +
                     " (and derived: Q, vorticity, grad(NAME); components NAME.x; magnitudes mag(NAME))");
    }
    if (!f->readable()) fail(text, "field '" + name + "' is a " + f->cls + " that cannot be read: " + f->unreadable);
    return *f;
  }

  QuantityDef from_field(const std::string& text, const FieldInfo& f) const {
    QuantityDef d;
    d.name = text;
    d.field = f.name;
    d.field_class = f.cls;
    d.value_components = f.components;
    d.value_type = value_type_of(f.cls);
    d.components = f.components == 3 && d.value_type == "vector" ? 3 : 1;
    d.dimensions = f.dimensions;
    return d;
  }

  QuantityDef whole_field(const std::string& text, const FieldInfo&) const {
    const FieldInfo& f = readable_field(text, text);
    QuantityDef d = from_field(text, f);
    if (d.value_type != "scalar" && d.value_type != "vector")
      fail(text, "it is a " + f.cls + ": build one of its components (" + joined(component_names(d.value_type), text + ".") +
                     ") or its magnitude mag(" + text + ")");
    return d;
  }

  QuantityDef component_or_base(const std::string& text, const std::string& whole) {
    if (const size_t dot = text.rfind('.'); dot != std::string::npos && dot + 1 < text.size()) {
      const std::string prefix = text.substr(0, dot), comp = text.substr(dot + 1);
      if (!field(text) && (field(prefix) || is_derived(prefix))) {
        QuantityDef d = base(prefix, whole);
        const auto& names = component_names(d.value_type);
        auto it = std::find(names.begin(), names.end(), comp);
        if (it == names.end())
          fail(whole, "'" + comp + "' is not a component of " + prefix + " (a " + d.value_type +
                          (names.empty() ? ", which has none" : ": " + joined(names)) + ")");
        d.name = whole;
        d.component = static_cast<int>(it - names.begin());
        d.components = 1;
        return d;
      }
    }
    return base(text, whole);
  }

  static bool is_derived(const std::string& text) {
    return text == "Q" || text == "vorticity" || argument_of(text, "Q") || argument_of(text, "vorticity") ||
           argument_of(text, "grad");
  }

  GradScheme scheme_for(const std::string& key) const {
    if (!opt_.grad_scheme) return case_grad_scheme(c_, key);
    if (auto s = parse_grad_scheme(*opt_.grad_scheme)) return *s;
    throw FoamError("--grad-scheme '" + *opt_.grad_scheme +
                    "': cfdtiles computes Gauss linear and cellLimited Gauss linear k (0 <= k <= 1)");
  }

  QuantityDef base(const std::string& text, const std::string& whole) {
    if (!is_derived(text) || field(text)) {
      QuantityDef d = from_field(whole, readable_field(whole, text));
      return d;
    }
    GradResult result = GradResult::gradient;
    std::string input;
    if (text == "Q" || text == "vorticity") {
      input = "U";
      result = text == "Q" ? GradResult::q_criterion : GradResult::vorticity;
    } else if (auto a = argument_of(text, "Q")) {
      input = *a;
      result = GradResult::q_criterion;
    } else if (auto v = argument_of(text, "vorticity")) {
      input = *v;
      result = GradResult::vorticity;
    } else {
      input = *argument_of(text, "grad");
    }
    const FieldInfo& f = readable_field(whole, input);
    if (f.cls != "volScalarField" && f.cls != "volVectorField")
      fail(whole, input + " is a " + f.cls + "; gradients are computed of volScalarField and volVectorField");
    if (result != GradResult::gradient && f.cls != "volVectorField")
      fail(whole, text + " is made from a velocity, and " + input + " is a " + f.cls);
    QuantityDef d;
    d.name = whole;
    d.source = QuantityDef::Source::derived;
    d.field = input;
    d.field_class = f.cls;
    d.dimensions = f.dimensions;
    d.dimensions[1] -= 1;  // per metre
    const std::string key = (result == GradResult::vorticity ? "curl(" : "grad(") + input + ")";
    const GradScheme scheme = scheme_for(key);
    d.scheme = scheme.text;
    switch (result) {
      case GradResult::gradient:
        d.value_components = 3 * f.components;
        d.value_type = f.components == 1 ? "vector" : "tensor";
        break;
      case GradResult::q_criterion:
        d.value_components = 1;
        d.value_type = "scalar";
        for (double& x : d.dimensions) x *= 2;
        break;
      case GradResult::vorticity:
        d.value_components = 3;
        d.value_type = "vector";
        break;
    }
    d.components = d.value_type == "vector" ? 3 : 1;
    DeriveRequest req{input, scheme, result};
    auto it = std::find_if(requests.begin(), requests.end(), [&](const DeriveRequest& r) {
      return r.field == req.field && r.scheme == req.scheme && r.result == req.result;
    });
    d.request = static_cast<size_t>(it - requests.begin());
    if (it == requests.end()) requests.push_back(req);
    return d;
  }

  const Case& c_;
  std::string time_;
  const QuantityOptions& opt_;
  std::vector<FieldInfo> fields_;

 public:
  std::vector<DeriveRequest> requests;
};

}  // namespace

std::string value_type_of(const std::string& field_class) {
  const auto cls = parse_field_class(field_class);
  return cls ? std::string(elem_name(cls->elem)) : std::string();
}

Quantities::Quantities(const Case& c, const std::string& time, const std::vector<std::string>& names,
                       QuantityOptions opt)
    : case_(c) {
  Resolver r(c, time, opt);
  if (names.empty()) {
    for (const FieldInfo& f : c.fields(time)) {
      if (f.cls != "volScalarField" && f.cls != "volVectorField") {
        skipped_.push_back(f.name + " (" + f.cls + (f.unreadable.empty() ? "" : ": " + f.unreadable) + ")");
      } else if (!f.readable()) {
        skipped_.push_back(f.name + " (" + f.unreadable + ")");
      } else {
        defs_.push_back(r.resolve(f.name));
      }
    }
    if (defs_.empty())
      throw FoamError(c.dir().string() + ": time " + time + " has no readable volScalarField or volVectorField");
  } else {
    for (const auto& name : names) {
      if (std::any_of(defs_.begin(), defs_.end(), [&](const QuantityDef& d) { return d.name == name; }))
        throw FoamError("quantity '" + name + "' is listed twice in --fields");
      defs_.push_back(r.resolve(name));
    }
  }
  for (auto& d : defs_) d.units = units_from_dimensions(d.dimensions);
  requests_ = std::move(r.requests);
  if (!requests_.empty()) derivation_ = std::make_unique<Derivation>(c, requests_);
}

Quantities::~Quantities() = default;

std::vector<std::pair<std::string, std::string>> Quantities::input_fields() const {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& d : defs_)
    if (std::none_of(out.begin(), out.end(), [&](const auto& f) { return f.first == d.field; }))
      out.emplace_back(d.field, d.field_class);
  return out;
}

std::vector<size_t> Quantities::prepare_pieces(const PieceSelection& wanted) const {
  return derivation_ ? derivation_->prepare_pieces(wanted) : std::vector<size_t>{};
}

int64_t Quantities::prepare_work(const PieceSelection& wanted) const {
  return derivation_ ? derivation_->prepare_work(wanted) : 0;
}

void Quantities::prepare(const std::string& time, const DeriveOptions& opt, const std::function<void(int64_t)>& progress,
                         const PieceSelection& wanted) {
  if (!derivation_) return;
  prepared_.clear();
  derivation_->prepare(time, opt, progress, wanted);
  prepared_ = time;
}

std::shared_ptr<SharedCells> Quantities::shared(size_t piece, const std::string& time, const DeriveOptions& opt) const {
  if (prepared_ != time)
    throw FoamError("derived quantities at time " + time + " opened before that time was prepared");
  std::lock_guard lock(mu_);
  auto& slot = shared_[{piece, time}];
  if (auto s = slot.lock()) return s;
  auto s = std::make_shared<SharedCells>(derivation_->open(piece, time, opt), requests_.size());
  slot = s;
  return s;
}

std::unique_ptr<FieldStream> Quantities::open(size_t piece, const std::string& time, size_t q,
                                              const DeriveOptions& opt) const {
  const QuantityDef& d = defs_.at(q);
  std::unique_ptr<FieldStream> in;
  if (d.source == QuantityDef::Source::field) {
    in = case_.piece(piece).field(time, d.field);
  } else {
    FieldInfo info;
    info.name = d.name;
    info.cls = "derived";
    info.components = d.value_components;
    info.file = case_.piece(piece).root() / time / d.field;
    in = derived_values(shared(piece, time, opt), d.request, std::move(info));
  }
  if (d.component < 0 && !d.magnitude) return in;
  return select_components(std::move(in), d);
}

std::unique_ptr<CentreStream> Quantities::centres(size_t piece, const std::string& time, const ReadOptions& ro,
                                                  const DeriveOptions& opt) const {
  if (!derivation_) return case_.piece(piece).centres(ro);
  return derived_centres(shared(piece, time, opt));
}

}  // namespace cfdtiles::foam
