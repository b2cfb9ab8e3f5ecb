#pragma once
// A minimal hand-written SVG line plot (no dependencies): stacked panels, each with a
// linear x axis (LoD), a linear or log10 y axis, ticks, labels and a legend.
#include <string>
#include <utility>
#include <vector>

namespace cfdtiles::accuracy {

enum class Dash { solid, dashed, dotted };

struct Series {
  std::string label;
  std::vector<std::pair<double, double>> points;  // (x, y); on a log axis y <= 0 is drawn at the bottom
  int colour = 0;                                 // index into a fixed palette
  Dash dash = Dash::solid;
};

struct Panel {
  std::string title, x_label, y_label;
  bool log_y = true;
  std::vector<Series> series;
};

std::string svg_plot(const std::vector<Panel>& panels);

// Escapes &, <, >, " for SVG/XML text.
std::string xml_escape(const std::string& s);

}  // namespace cfdtiles::accuracy
