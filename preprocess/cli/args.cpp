#include "args.hpp"

#include <charconv>
#include <cmath>

#include "command.hpp"

namespace cfdtiles::cli {

Args::Args(std::span<const std::string> argv, std::set<std::string> valued, std::set<std::string> flags) {
  for (size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a.size() > 2 && a.rfind("--", 0) == 0) {
      std::string name = a.substr(2);
      std::optional<std::string> value;
      if (auto eq = name.find('='); eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
      }
      if (flags.count(name)) {
        if (value) throw UsageError("option --" + name + " takes no value");
        flags_set_.insert(name);
      } else if (valued.count(name)) {
        if (!value) {
          if (i + 1 >= argv.size()) throw UsageError("option --" + name + " needs a value");
          value = argv[++i];
        }
        values_.emplace_back(name, *value);
      } else {
        throw UsageError("unknown option --" + name);
      }
    } else {
      positionals_.push_back(a);
    }
  }
}

bool Args::flag(const std::string& name) const { return flags_set_.count(name) > 0; }

std::optional<std::string> Args::get(const std::string& name) const {
  std::optional<std::string> last;
  for (const auto& [k, v] : values_)
    if (k == name) last = v;
  return last;
}

std::string Args::get_or(const std::string& name, const std::string& fallback) const {
  auto v = get(name);
  return v ? *v : fallback;
}

std::optional<double> Args::get_double(const std::string& name) const {
  auto v = get(name);
  if (!v) return std::nullopt;
  return parse_double(name, *v);
}

std::optional<int64_t> Args::get_int(const std::string& name) const {
  auto v = get(name);
  if (!v) return std::nullopt;
  return parse_int(name, *v);
}

std::optional<uint64_t> Args::get_bytes(const std::string& name) const {
  auto v = get(name);
  if (!v) return std::nullopt;
  return parse_bytes(name, *v);
}

std::vector<std::string> Args::get_list(const std::string& name) const {
  std::vector<std::string> out;
  auto v = get(name);
  if (!v) return out;
  size_t start = 0;
  while (start <= v->size()) {
    size_t comma = v->find(',', start);
    if (comma == std::string::npos) comma = v->size();
    std::string item = v->substr(start, comma - start);
    if (item.empty()) throw UsageError("option --" + name + ": empty item in list '" + *v + "'");
    out.push_back(item);
    start = comma + 1;
  }
  return out;
}

double parse_double(const std::string& option, const std::string& text) {
  double d = 0;
  const char* b = text.data();
  const char* e = b + text.size();
  if (b != e && *b == '+') ++b;
  auto [p, ec] = std::from_chars(b, e, d);
  if (ec != std::errc() || p != e || !std::isfinite(d))
    throw UsageError("option --" + option + ": '" + text + "' is not a finite number");
  return d;
}

int64_t parse_int(const std::string& option, const std::string& text) {
  int64_t v = 0;
  const char* b = text.data();
  const char* e = b + text.size();
  auto [p, ec] = std::from_chars(b, e, v);
  if (ec != std::errc() || p != e) throw UsageError("option --" + option + ": '" + text + "' is not an integer");
  return v;
}

uint64_t parse_bytes(const std::string& option, const std::string& text) {
  if (text.empty()) throw UsageError("option --" + option + ": empty size");
  uint64_t mult = 1;
  std::string digits = text;
  switch (text.back()) {
    case 'k': case 'K': mult = 1ull << 10; digits.pop_back(); break;
    case 'm': case 'M': mult = 1ull << 20; digits.pop_back(); break;
    case 'g': case 'G': mult = 1ull << 30; digits.pop_back(); break;
    case 't': case 'T': mult = 1ull << 40; digits.pop_back(); break;
    default: break;
  }
  uint64_t v = 0;
  auto [p, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
  if (ec != std::errc() || p != digits.data() + digits.size() || digits.empty())
    throw UsageError("option --" + option + ": '" + text + "' is not a size (e.g. 512M, 2G)");
  if (v > UINT64_MAX / mult) throw UsageError("option --" + option + ": '" + text + "' is too large");
  return v * mult;
}

}  // namespace cfdtiles::cli
