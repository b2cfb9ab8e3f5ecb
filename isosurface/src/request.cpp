#include "cfdtiles/isosurface/request.hpp"

#include <charconv>
#include <cmath>

namespace cfdtiles::iso {
namespace {

std::string number(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string quantity_list(const Manifest& m) {
  std::string s;
  for (const Quantity& q : m.quantities)
    if (q.kind != "flags") s += (s.empty() ? "" : " ") + q.name;
  return s;
}

// The quantity's position, or -1 with the reason.
int field_quantity(const Manifest& m, const std::string& name, std::string& why) {
  const int q = m.quantity_index(name);
  if (q < 0) {
    why = "no quantity '" + name + "'; quantities: " + quantity_list(m);
    return -1;
  }
  if (m.quantities[static_cast<size_t>(q)].kind == "flags") {
    why = "'" + name + "' holds voxel flags, not a field; quantities: " + quantity_list(m);
    return -1;
  }
  return q;
}

}  // namespace

std::optional<ResolvedIso> resolve(const Manifest& m, const IsoRequest& r, IsoError& error) {
  auto fail = [&](IsoParam p, std::string why) {
    error = IsoError{p, std::move(why)};
    return std::nullopt;
  };
  ResolvedIso out;
  out.request = r;
  std::string why;
  out.quantity = field_quantity(m, r.quantity, why);
  if (out.quantity < 0) return fail(IsoParam::quantity, why);
  out.magnitude = m.quantities[static_cast<size_t>(out.quantity)].components > 1;
  if (!std::isfinite(r.value)) return fail(IsoParam::value, "must be a finite number");
  if (r.lod < 0 || r.lod > m.max_lod)
    return fail(IsoParam::lod, std::to_string(r.lod) + " is outside 0.." + std::to_string(m.max_lod));
  out.lod = r.lod;
  if (r.time) {
    const int64_t t = m.time_index(*r.time);
    if (t < 0) {
      std::string list;
      for (const std::string& name : m.times) list += (list.empty() ? "" : " ") + name;
      return fail(IsoParam::time, "no time '" + *r.time + "'; times: " + list);
    }
    out.time = static_cast<uint32_t>(t);
  }
  if (r.bounds) {
    for (int d = 0; d < 3; ++d) {
      if (!std::isfinite(r.bounds->min[d]) || !std::isfinite(r.bounds->max[d]))
        return fail(IsoParam::bounds, "must be six finite numbers x0,y0,z0,x1,y1,z1");
      if (r.bounds->min[d] > r.bounds->max[d])
        return fail(IsoParam::bounds, "min above max on axis " + std::string(1, "xyz"[d]));
    }
  }
  if (r.color_by) {
    out.color = field_quantity(m, *r.color_by, why);
    if (out.color < 0) return fail(IsoParam::color_by, why);
    out.color_magnitude = m.quantities[static_cast<size_t>(out.color)].components > 1;
  }
  return out;
}

std::optional<Box> parse_bounds(std::string_view text) {
  double v[6];
  size_t at = 0;
  for (int i = 0; i < 6; ++i) {
    const size_t comma = i < 5 ? text.find(',', at) : text.size();
    if (comma == std::string_view::npos) return std::nullopt;
    const char* b = text.data() + at;
    const char* e = text.data() + comma;
    if (b != e && *b == '+') ++b;
    const auto [p, ec] = std::from_chars(b, e, v[i]);
    if (ec != std::errc() || p != e || b == e || !std::isfinite(v[i])) return std::nullopt;
    at = comma + 1;
  }
  if (v[0] > v[3] || v[1] > v[4] || v[2] > v[5]) return std::nullopt;
  return Box{{v[0], v[1], v[2]}, {v[3], v[4], v[5]}};
}

std::string canonical_text(const ResolvedIso& r) {
  std::string s = "isosurface v" + std::to_string(kIsoFormatVersion) + " q=" + r.request.quantity +
                  " value=" + number(r.request.value) + " lod=" + std::to_string(r.lod) +
                  " time=" + std::to_string(r.time);
  if (r.request.bounds) {
    s += " bounds=";
    for (int d = 0; d < 3; ++d) s += number(r.request.bounds->min[d]) + ",";
    for (int d = 0; d < 3; ++d) s += number(r.request.bounds->max[d]) + (d < 2 ? "," : "");
  }
  if (r.color >= 0) s += " colorBy=" + *r.request.color_by;
  return s;
}

}  // namespace cfdtiles::iso
