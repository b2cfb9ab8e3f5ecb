#include "cfdtiles/server/config.hpp"

#include <charconv>
#include <cmath>
#include <functional>

#include "cfdtiles/cli_app.hpp"
#include "cfdtiles/server/http_util.hpp"

namespace cfdtiles::server {

namespace {

std::optional<double> parse_seconds(std::string_view s) {
  double v = 0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc{} || end != s.data() + s.size() || !std::isfinite(v) || v <= 0 || v > 86400) return std::nullopt;
  return v;
}

// An option whose value `take` checks and stores; when it refuses, the error is
// "--name VALUE: what".
void add(CLI::App& app, const std::string& name, const std::string& type, const std::string& help, const char* what,
         std::function<bool(const std::string&)> take) {
  app.add_option_function<std::string>(
         "--" + name,
         [name, what, accept = std::move(take)](const std::string& v) {
           if (!accept(v)) throw cli::UsageError("--" + name + " " + v + ": " + what);
         },
         help)
      ->type_name(type);
}

// An unsigned count in [lo, hi] into `out`.
template <class T>
std::function<bool(const std::string&)> count_into(T& out, uint64_t lo, uint64_t hi) {
  return [&out, lo, hi](const std::string& v) {
    const auto n = parse_uint(v);
    if (!n || *n < lo || *n > hi) return false;
    out = static_cast<T>(*n);
    return true;
  };
}

std::function<bool(const std::string&)> seconds_into(double& out) {
  return [&out](const std::string& v) {
    const auto s = parse_seconds(v);
    if (s) out = *s;
    return s.has_value();
  };
}

// The options, declared on `app`, storing into `c`.
void declare(CLI::App& app, Config& c) {
  cli::configure(app);
  app.footer(
      "A dataset that is damaged or unreadable is listed as unavailable and answers 503; the\n"
      "others are served. Datasets given with --data are watched too (rebuilt with --force).\n"
      "Prints \"listening on http://HOST:PORT/\" once ready.");
  app.add_option_function<std::vector<std::string>>(
         "--data",
         [&c](const std::vector<std::string>& specs) {
           for (const std::string& v : specs) {
             std::string error;
             auto spec = parse_dataset_spec(v, error);
             if (!spec) throw cli::UsageError(error);
             c.datasets.push_back(std::move(*spec));
           }
         },
         "dataset directory (named after the directory, or NAME); repeatable")
      ->type_name("DIR|NAME=DIR")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option_function<std::vector<std::string>>(
         "--data-root",
         [&c](const std::vector<std::string>& roots) {
           for (const std::string& v : roots) {
             if (v.empty()) throw cli::UsageError("--data-root " + v + ": expected a directory");
             c.data_roots.push_back(v);
           }
         },
         "every subdirectory holding a manifest.json is a dataset named after it (hidden ones and *.tmp-* "
         "skipped); watched: datasets published, rebuilt or removed there are served or dropped within 2 s; "
         "repeatable")
      ->type_name("DIR")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option("--bind", c.bind, "address to listen on (default 127.0.0.1)")->type_name("ADDR");
  add(app, "port", "N", "TCP port (default 8080; 0 picks a free one)", "expected a port number 0-65535",
      count_into(c.port, 0, 65535));
  add(app, "threads", "N", "I/O threads (default: hardware threads)", "expected 1-256", count_into(c.threads, 1, 256));
  cli::add_byte_size(app, "cache", c.cache_bytes, "tile cache budget, e.g. 256M, 2G (default 256M; 0 disables)");
  app.add_option("--web", c.web, "serve the web client from DIR at /")->type_name("DIR");
  app.add_option("--access-log", c.access_log, "one line per request (method target status bytes us)")
      ->type_name("FILE|-");
  add(app, "max-connections", "N", "open connections before new ones get 503 (default 1024)", "expected 1-1000000",
      count_into(c.max_connections, 1, 1000000));
  add(app, "timeout", "SECONDS", "request header read / keep-alive idle / write progress timeout (default 10)",
      "expected seconds > 0", seconds_into(c.timeout_s));
  add(app, "max-header-bytes", "N", "request line + headers limit (default 8192)", "expected 256 to 1048576",
      count_into(c.max_header_bytes, 256, 1u << 20));
  add(app, "shutdown-grace", "SECONDS", "time in-flight responses get after SIGINT/SIGTERM (default 10)",
      "expected seconds > 0", seconds_into(c.shutdown_grace_s));
  add(app, "iso-workers", "N", "iso-surface extraction threads, apart from the I/O threads (default 2)",
      "expected 1-256", count_into(c.iso_workers, 1, 256));
  add(app, "iso-queue", "N", "iso-surface requests waiting for a worker before 503 (default 16)", "expected 0-100000",
      count_into(c.iso_queue, 0, 100000));
  add(app, "iso-max-triangles", "N", "estimated or actual triangles over this get 422 (default 10000000)",
      "expected 1-1000000000", count_into(c.iso_max_triangles, 1, 1'000'000'000));
  cli::add_byte_size(app, "iso-cache", c.iso_cache_bytes,
                     "cache of finished iso-surface files (default 256M; 0 disables)");
}

CLI::App make_app() {
  return CLI::App("Serves preprocessed cfdtiles datasets (and the web client) over HTTP.", "cfdtiles-serve");
}

}  // namespace

std::string usage() {
  Config c;
  CLI::App app = make_app();
  declare(app, c);
  return app.help();
}

std::optional<Config> parse_args(const std::vector<std::string>& args, std::string& error) {
  Config c;
  CLI::App app = make_app();
  declare(app, c);
  try {
    if (!cli::parse(app, args)) {
      c.help = true;
      return c;
    }
  } catch (const cli::UsageError& e) {
    error = std::string(e.what()) + " (see --help)";
    return std::nullopt;
  }
  if (c.datasets.empty() && c.data_roots.empty()) {
    error = "at least one --data DIR or --data-root DIR is needed (see --help)";
    return std::nullopt;
  }
  for (size_t i = 0; i < c.datasets.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (c.datasets[i].name == c.datasets[j].name) {
        error = "--data " + c.datasets[i].dir.string() + ": dataset name '" + c.datasets[i].name +
                "' used twice (use --data name=DIR)";
        return std::nullopt;
      }
  return c;
}

}  // namespace cfdtiles::server
