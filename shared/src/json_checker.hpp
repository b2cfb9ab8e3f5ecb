#pragma once
// Typed access to a parsed JSON document for the validating manifest reader: every accessor
// checks the type (and range) first and reports the first failure as
// "<property path>: <what is wrong>", so nothing here throws.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "cfdtiles/grid.hpp"

namespace cfdtiles::manifest_json {

using nlohmann::json;

inline std::string join(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}
inline std::string at(const std::string& path, size_t i) { return path + "[" + std::to_string(i) + "]"; }

inline bool nearly_equal(double a, double b) {
  return std::fabs(a - b) <= 1e-12 * std::max({1.0, std::fabs(a), std::fabs(b)});
}

inline std::string vec_text(const glm::dvec3& v) {
  std::ostringstream s;
  s.precision(17);
  s << "[" << v.x << ", " << v.y << ", " << v.z << "]";
  return s.str();
}

// Typed access with the property path in every message; the first failure wins.
class Checker {
 public:
  std::string error;

  bool fail(const std::string& path, const std::string& what) {
    if (error.empty()) error = path + ": " + what;
    return false;
  }

  const json* member(const json& obj, const std::string& path, std::string_view key, bool required = true) {
    auto it = obj.find(key);
    if (it == obj.end()) {
      if (required) fail(join(path, key), "missing");
      return nullptr;
    }
    return &*it;
  }

  bool object(const json& j, const std::string& path) {
    return j.is_object() || fail(path, std::string("expected an object, got ") + j.type_name());
  }

  // The required members `keys` of the object j, in the order given (bind them with
  // `const auto [a, b] = *found`); nothing when j is no object or a member is missing (the
  // first one missing is reported).
  template <class... Keys>
  std::optional<std::array<const json*, sizeof...(Keys)>> members(const json& j, const std::string& path, Keys... keys) {
    if (!object(j, path)) return std::nullopt;
    const std::array<const json*, sizeof...(Keys)> found{member(j, path, keys)...};  // braces: left to right
    if (std::find(found.begin(), found.end(), nullptr) != found.end()) return std::nullopt;
    return found;
  }
  // members() of the object that is obj's member `key`.
  template <class... Keys>
  std::optional<std::array<const json*, sizeof...(Keys)>> members_of(const json& obj, const std::string& path,
                                                                     std::string_view key, Keys... keys) {
    const json* j = member(obj, path, key);
    if (!j) return std::nullopt;
    return members(*j, join(path, key), keys...);
  }

  bool array(const json& j, const std::string& path, size_t expected = npos, const char* why = "") {
    if (!j.is_array()) return fail(path, std::string("expected an array, got ") + j.type_name());
    if (expected != npos && j.size() != expected)
      return fail(path,
                  "expected " + std::to_string(expected) + " entries" + why + ", got " + std::to_string(j.size()));
    return true;
  }

  bool string(const json& j, const std::string& path, std::string& out) {
    if (!j.is_string()) return fail(path, std::string("expected a string, got ") + j.type_name());
    out = j.get<std::string>();
    return true;
  }

  bool boolean(const json& j, const std::string& path, bool& out) {
    if (!j.is_boolean()) return fail(path, std::string("expected true or false, got ") + j.type_name());
    out = j.get<bool>();
    return true;
  }

  bool integer(const json& j, const std::string& path, int64_t& out, int64_t lo = 0,
               int64_t hi = std::numeric_limits<int64_t>::max()) {
    if (!j.is_number_integer()) return fail(path, std::string("expected an integer, got ") + j.type_name());
    if (j.is_number_unsigned() && j.get<uint64_t>() > static_cast<uint64_t>(hi))
      return fail(path, std::to_string(j.get<uint64_t>()) + " is larger than " + std::to_string(hi));
    out = j.get<int64_t>();
    if (out < lo || out > hi)
      return fail(path, std::to_string(out) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return true;
  }

  bool unsigned_int(const json& j, const std::string& path, uint64_t& out) {
    if (!j.is_number_integer()) return fail(path, std::string("expected a non-negative integer, got ") + j.type_name());
    // Parsed text gives number_unsigned; a json built in C++ from an int is number_integer.
    if (!j.is_number_unsigned() && j.get<int64_t>() < 0)
      return fail(path, std::to_string(j.get<int64_t>()) + " is negative");
    out = j.get<uint64_t>();
    return true;
  }

  bool number(const json& j, const std::string& path, double& out) {
    if (!j.is_number()) return fail(path, std::string("expected a number, got ") + j.type_name());
    out = j.get<double>();
    return std::isfinite(out) || fail(path, "not a finite number");
  }

  bool numbers(const json& j, const std::string& path, std::vector<double>& out, size_t expected = npos) {
    if (!array(j, path, expected)) return false;
    out.resize(j.size());
    for (size_t i = 0; i < j.size(); ++i)
      if (!number(j[i], at(path, i), out[i])) return false;
    return true;
  }

  bool vec3(const json& j, const std::string& path, glm::dvec3& out) {
    std::vector<double> v;
    if (!numbers(j, path, v, 3)) return false;
    out = {v[0], v[1], v[2]};
    return true;
  }

  bool box(const json& j, const std::string& path, Box& out) {
    if (!object(j, path)) return false;
    const json* lo = member(j, path, "min");
    const json* hi = member(j, path, "max");
    if (!lo || !hi || !vec3(*lo, join(path, "min"), out.min) || !vec3(*hi, join(path, "max"), out.max)) return false;
    for (int d = 0; d < 3; ++d)
      if (out.min[d] > out.max[d]) return fail(join(path, "min"), std::string("greater than max on axis ") + "xyz"[d]);
    return true;
  }

  // A plain file name inside the dataset directory: no separators, no "..".
  bool file_name(const json& j, const std::string& path, std::string& out) {
    if (!string(j, path, out)) return false;
    if (out.empty() || out == "." || out == ".." || out.find('/') != std::string::npos ||
        out.find('\\') != std::string::npos)
      return fail(path, "\"" + out + "\" is not a plain file name inside the dataset");
    return true;
  }

  static constexpr size_t npos = static_cast<size_t>(-1);
};

}  // namespace cfdtiles::manifest_json
