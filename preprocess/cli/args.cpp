#include "args.hpp"

#include <charconv>
#include <cmath>

namespace cfdtiles::cli {

Args& Args::positional(const std::string& name, const std::string& help, bool required) {
  const bool many = name.size() > 3 && name.compare(name.size() - 3, 3, "...") == 0;
  const std::string bare = many ? name.substr(0, name.size() - 3) : name;
  CLI::Option* o = many ? app_.add_option(bare, rest_, help)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
                        : app_.add_option(bare, positional_values_[bare], help);
  o->required(required);
  positional_names_.push_back(bare);
  return *this;
}

Args& Args::value(const std::string& name, const std::string& value_name, const std::string& help,
                  const std::string& short_name) {
  const std::string spec = (short_name.empty() ? "" : "-" + short_name + ",") + "--" + name;
  app_.add_option(spec, values_[name], help)->type_name(value_name);
  return *this;
}

Args& Args::flag(const std::string& name, const std::string& help) {
  app_.add_flag("--" + name, help);
  return *this;
}

const CLI::Option& Args::option(const std::string& name) const {
  const CLI::Option* o = app_.get_option_no_throw("--" + name);
  if (!o) throw std::logic_error("option --" + name + " was not declared");
  return *o;
}

std::vector<std::string> Args::positionals() const {
  std::vector<std::string> out;
  for (const std::string& name : positional_names_) {
    if (app_.get_option_no_throw(name)->count() == 0) continue;
    if (auto it = positional_values_.find(name); it != positional_values_.end())
      out.push_back(it->second);
    else
      out.insert(out.end(), rest_.begin(), rest_.end());
  }
  return out;
}

bool Args::flag(const std::string& name) const { return option(name).count() > 0; }

std::optional<std::string> Args::get(const std::string& name) const {
  if (option(name).count() == 0) return std::nullopt;
  return values_.at(name);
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
  return byte_size_arg(name, *v);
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

}  // namespace cfdtiles::cli
