#include "cfdtiles/cli_app.hpp"

#include <algorithm>
#include <memory>
#include <sstream>

#include "cfdtiles/byte_size.hpp"

namespace cfdtiles::cli {
namespace {

constexpr size_t kHelpWidth = 100;

// CLI11's formatter with option descriptions wrapped at word boundaries to kHelpWidth (it
// indents what follows each '\n' to the description column).
class WrappingFormatter : public CLI::Formatter {
 public:
  std::string make_option_desc(const CLI::Option* opt) const override {
    const std::string text = CLI::Formatter::make_option_desc(opt);
    const size_t width = kHelpWidth > get_column_width() + 20 ? kHelpWidth - get_column_width() : 20;
    std::string out;
    size_t line = 0;
    std::istringstream words(text);
    for (std::string word; words >> word;) {
      if (line > 0 && line + 1 + word.size() > width) {
        out += '\n';
        line = 0;
      } else if (line > 0) {
        out += ' ';
        ++line;
      }
      out += word;
      line += word.size();
    }
    return out;
  }
};

}  // namespace

void configure(CLI::App& app) {
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.allow_extras();
  auto formatter = std::make_shared<WrappingFormatter>();
  formatter->column_width(30);
  app.formatter(formatter);
}

void check_extras(const CLI::App& app) {
  for (const std::string& extra : app.remaining(true)) {
    if (extra.size() > 1 && extra[0] == '-') {
      // "--name=value": the name alone is what is unknown.
      throw UsageError("unknown option " + extra.substr(0, extra.find('=')));
    }
    throw UsageError("unexpected argument '" + extra + "'");
  }
}

bool parse(CLI::App& app, std::vector<std::string> args) {
  std::reverse(args.begin(), args.end());  // CLI11 takes the arguments from the back
  try {
    app.parse(args);
  } catch (const CLI::CallForHelp&) {
    return false;
  } catch (const CLI::CallForAllHelp&) {
    return false;
  } catch (const CLI::ParseError& e) {
    throw UsageError(e.what());
  }
  check_extras(app);
  return true;
}

uint64_t byte_size_arg(const std::string& option, const std::string& text) {
  const auto bytes = parse_byte_size(text);
  if (!bytes) throw UsageError("option --" + option + ": '" + text + "' is not a size (e.g. 512M, 2G, 1GiB)");
  return *bytes;
}

CLI::Option* add_byte_size(CLI::App& app, const std::string& name, uint64_t& bytes, const std::string& help) {
  return app
      .add_option_function<std::string>(
          "--" + name, [name, &bytes](const std::string& text) { bytes = byte_size_arg(name, text); }, help)
      ->type_name("SIZE");
}

}  // namespace cfdtiles::cli
