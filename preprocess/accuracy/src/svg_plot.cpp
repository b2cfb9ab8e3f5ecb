#include "cfdtiles/accuracy/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace cfdtiles::accuracy {
namespace {

constexpr const char* kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b"};
constexpr int kWidth = 760, kPanelHeight = 300, kLeft = 80, kRight = 200, kTop = 40, kBottom = 50;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  bool empty() const { return !(lo <= hi); }
};

void panel_svg(std::ostringstream& o, const Panel& p, int y0) {
  Range xr, yr;
  for (const auto& s : p.series)
    for (auto [x, y] : s.points) {
      xr.lo = std::min(xr.lo, x);
      xr.hi = std::max(xr.hi, x);
      if (p.log_y && !(y > 0)) continue;
      if (!std::isfinite(y)) continue;
      const double v = p.log_y ? std::log10(y) : y;
      yr.lo = std::min(yr.lo, v);
      yr.hi = std::max(yr.hi, v);
    }
  if (xr.empty()) xr = {0, 1};
  if (yr.empty()) yr = {0, 1};
  if (p.log_y) {
    yr.lo = std::floor(yr.lo);
    yr.hi = std::ceil(yr.hi);
  }
  if (xr.hi == xr.lo) xr.hi = xr.lo + 1;
  if (yr.hi == yr.lo) yr.hi = yr.lo + 1;
  const double w = kWidth - kLeft - kRight, h = kPanelHeight - kTop - kBottom;
  auto px = [&](double x) { return kLeft + (x - xr.lo) / (xr.hi - xr.lo) * w; };
  auto py = [&](double y) {
    double v = p.log_y ? (y > 0 ? std::log10(y) : yr.lo) : y;
    v = std::clamp(v, yr.lo, yr.hi);
    return y0 + kTop + h - (v - yr.lo) / (yr.hi - yr.lo) * h;
  };
  o << "<text x=\"" << kLeft << "\" y=\"" << y0 + 24 << "\" font-size=\"15\" font-weight=\"bold\">"
    << xml_escape(p.title) << "</text>\n";
  o << "<rect x=\"" << kLeft << "\" y=\"" << y0 + kTop << "\" width=\"" << w << "\" height=\"" << h
    << "\" fill=\"none\" stroke=\"#444\"/>\n";
  // x ticks: integers (LoDs)
  for (double x = std::ceil(xr.lo); x <= xr.hi; x += 1) {
    o << "<line x1=\"" << px(x) << "\" x2=\"" << px(x) << "\" y1=\"" << y0 + kTop + h << "\" y2=\"" << y0 + kTop + h + 5
      << "\" stroke=\"#444\"/><text x=\"" << px(x) << "\" y=\"" << y0 + kTop + h + 18
      << "\" font-size=\"11\" text-anchor=\"middle\">" << num(x) << "</text>\n";
  }
  // y ticks: decades (log) or 5 steps (linear)
  const int steps = p.log_y ? static_cast<int>(yr.hi - yr.lo) : 5;
  for (int i = 0; i <= steps; ++i) {
    const double v = yr.lo + (yr.hi - yr.lo) * i / std::max(1, steps);
    const double y = y0 + kTop + h - (v - yr.lo) / (yr.hi - yr.lo) * h;
    o << "<line x1=\"" << kLeft << "\" x2=\"" << kLeft + w << "\" y1=\"" << y << "\" y2=\"" << y
      << "\" stroke=\"#ddd\"/><text x=\"" << kLeft - 6 << "\" y=\"" << y + 4
      << "\" font-size=\"11\" text-anchor=\"end\">" << (p.log_y ? "1e" + num(v) : num(v)) << "</text>\n";
  }
  o << "<text x=\"" << kLeft + w / 2 << "\" y=\"" << y0 + kPanelHeight - 12
    << "\" font-size=\"12\" text-anchor=\"middle\">" << xml_escape(p.x_label) << "</text>\n";
  o << "<text transform=\"translate(18," << y0 + kTop + h / 2 << ") rotate(-90)\" font-size=\"12\" "
    << "text-anchor=\"middle\">" << xml_escape(p.y_label) << "</text>\n";
  int legend = 0;
  for (const auto& s : p.series) {
    const char* colour = kPalette[static_cast<size_t>(s.colour) % std::size(kPalette)];
    const char* dash = s.dash == Dash::dashed   ? " stroke-dasharray=\"6,4\""
                       : s.dash == Dash::dotted ? " stroke-dasharray=\"2,3\""
                                                : "";
    o << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"2\"" << dash << " points=\"";
    for (auto [x, y] : s.points)
      if (std::isfinite(y)) o << px(x) << "," << py(y) << " ";
    o << "\"/>\n";
    for (auto [x, y] : s.points)
      if (std::isfinite(y))
        o << "<circle cx=\"" << px(x) << "\" cy=\"" << py(y) << "\" r=\"3\" fill=\"" << colour << "\"/>\n";
    const double ly = y0 + kTop + 10 + 18 * legend++;
    o << "<line x1=\"" << kLeft + w + 12 << "\" x2=\"" << kLeft + w + 40 << "\" y1=\"" << ly << "\" y2=\"" << ly
      << "\" stroke=\"" << colour << "\" stroke-width=\"2\"" << dash << "/><text x=\"" << kLeft + w + 46 << "\" y=\""
      << ly + 4 << "\" font-size=\"12\">" << xml_escape(s.label) << "</text>\n";
  }
}

}  // namespace

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string svg_plot(const std::vector<Panel>& panels) {
  std::ostringstream o;
  const int height = kPanelHeight * static_cast<int>(std::max<size_t>(1, panels.size()));
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kWidth << "\" height=\"" << height << "\" viewBox=\"0 0 "
    << kWidth << " " << height << "\" font-family=\"sans-serif\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  for (size_t i = 0; i < panels.size(); ++i) panel_svg(o, panels[i], static_cast<int>(i) * kPanelHeight);
  o << "</svg>\n";
  return o.str();
}

}  // namespace cfdtiles::accuracy
