#pragma once
// A small SVG plotting writer: stacked panels with axes, ticks, labels,
// legend, polylines (NaN breaks a line), markers and dashed reference lines.
#include <string>
#include <vector>

namespace sca::runner::svg {

struct Series {
  std::vector<double> x, y;
  std::string color = "#1f77b4";
  std::string label;        ///< empty: not in the legend
  bool dashed = false;
  bool markers = false;     ///< draw points instead of a line
  double width = 1.6;
};

/// A dashed reference line across the panel: y = value (horizontal) or x = value.
struct RefLine {
  bool horizontal = true;
  double value = 0.0;
  std::string color = "#888888";
  std::string label;
};

struct Panel {
  std::string title, xlabel, ylabel;
  std::vector<Series> series;
  std::vector<RefLine> lines;
  bool equal_aspect = false;  ///< same scale on both axes (paths in space)
};

/// Panels stacked top to bottom in one SVG document.
std::string render(const std::vector<Panel>& panels, const std::string& title, double width = 720.0,
                   double panel_height = 220.0);

/// "Nice" tick positions covering [lo, hi] (steps of 1, 2 or 5 times a power of ten).
std::vector<double> niceTicks(double lo, double hi, int target = 6);

std::string escape(const std::string& text);

}  // namespace sca::runner::svg
