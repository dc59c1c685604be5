#include <sca/runner/svg.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace sca::runner::svg {

namespace {

struct Box {
  double x0, y0, w, h;          // pixel area of the plot
  double xlo, xhi, ylo, yhi;    // data range
  double px(double x) const { return x0 + (x - xlo) / (xhi - xlo) * w; }
  double py(double y) const { return y0 + h - (y - ylo) / (yhi - ylo) * h; }
};

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

std::string tickLabel(double v, double step) {
  if (std::abs(v) < step * 1e-6) v = 0.0;
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

void range(double& lo, double& hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    lo = 0.0;
    hi = 1.0;
  } else if (hi - lo < 1e-12) {
    const double pad = std::max(std::abs(lo) * 0.1, 0.5e-3);
    lo -= pad;
    hi += pad;
  } else {
    const double pad = 0.05 * (hi - lo);
    lo -= pad;
    hi += pad;
  }
}

}  // namespace

std::string escape(const std::string& text) {
  std::string o;
  for (char c : text) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

std::vector<double> niceTicks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return ticks;
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  for (double t = std::ceil(lo / step) * step; t <= hi + step * 1e-9; t += step) ticks.push_back(t);
  return ticks;
}

namespace {

/// The data range of a panel: its series and lines, padded; equal scales on
/// both axes if asked for.
void dataRange(const Panel& p, Box& b) {
  double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
  for (const auto& se : p.series)
    for (std::size_t i = 0; i < se.x.size() && i < se.y.size(); ++i)
      if (std::isfinite(se.x[i]) && std::isfinite(se.y[i])) {
        xlo = std::min(xlo, se.x[i]);
        xhi = std::max(xhi, se.x[i]);
        ylo = std::min(ylo, se.y[i]);
        yhi = std::max(yhi, se.y[i]);
      }
  for (const auto& l : p.lines) {
    if (!std::isfinite(l.value)) continue;
    double& lo = l.horizontal ? ylo : xlo;
    double& hi = l.horizontal ? yhi : xhi;
    lo = std::min(lo, l.value);
    hi = std::max(hi, l.value);
  }
  range(xlo, xhi);
  range(ylo, yhi);
  if (p.equal_aspect) {
    const double sx = b.w / (xhi - xlo), sy = b.h / (yhi - ylo), sc = std::min(sx, sy);
    const double cx = 0.5 * (xlo + xhi), cy = 0.5 * (ylo + yhi);
    xlo = cx - 0.5 * b.w / sc;
    xhi = cx + 0.5 * b.w / sc;
    ylo = cy - 0.5 * b.h / sc;
    yhi = cy + 0.5 * b.h / sc;
  }
  b.xlo = xlo;
  b.xhi = xhi;
  b.ylo = ylo;
  b.yhi = yhi;
}

// Grid and ticks.
void gridAndTicks(std::string& s, const Box& b) {
  const auto xt = niceTicks(b.xlo, b.xhi), yt = niceTicks(b.ylo, b.yhi);
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1.0, ystep = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
  for (double t : xt) {
    const double x = b.px(t);
    s += "<line x1=\"" + num(x) + "\" y1=\"" + num(b.y0) + "\" x2=\"" + num(x) + "\" y2=\"" + num(b.y0 + b.h) +
         "\" stroke=\"#e6e6e6\"/>\n";
    s += "<line x1=\"" + num(x) + "\" y1=\"" + num(b.y0 + b.h) + "\" x2=\"" + num(x) + "\" y2=\"" +
         num(b.y0 + b.h + 5) + "\" stroke=\"black\"/>\n";
    s += "<text x=\"" + num(x) + "\" y=\"" + num(b.y0 + b.h + 18) + "\" font-size=\"11\" text-anchor=\"middle\">" +
         tickLabel(t, xstep) + "</text>\n";
  }
  for (double t : yt) {
    const double y = b.py(t);
    s += "<line x1=\"" + num(b.x0) + "\" y1=\"" + num(y) + "\" x2=\"" + num(b.x0 + b.w) + "\" y2=\"" + num(y) +
         "\" stroke=\"#e6e6e6\"/>\n";
    s += "<line x1=\"" + num(b.x0 - 5) + "\" y1=\"" + num(y) + "\" x2=\"" + num(b.x0) + "\" y2=\"" + num(y) +
         "\" stroke=\"black\"/>\n";
    s += "<text x=\"" + num(b.x0 - 8) + "\" y=\"" + num(y + 4) + "\" font-size=\"11\" text-anchor=\"end\">" +
         tickLabel(t, ystep) + "</text>\n";
  }
}

/// The frame of the plot area and the axis labels.
void frameAndLabels(std::string& s, const Panel& p, const Box& b) {
  s += "<rect x=\"" + num(b.x0) + "\" y=\"" + num(b.y0) + "\" width=\"" + num(b.w) + "\" height=\"" + num(b.h) +
       "\" fill=\"none\" stroke=\"black\"/>\n";
  s += "<text x=\"" + num(b.x0 + b.w / 2) + "\" y=\"" + num(b.y0 + b.h + 36) +
       "\" font-size=\"12\" text-anchor=\"middle\">" + escape(p.xlabel) + "</text>\n";
  const double yl = b.y0 + b.h / 2;
  s += "<text x=\"" + num(18) + "\" y=\"" + num(yl) + "\" font-size=\"12\" text-anchor=\"middle\" transform=\"rotate(-90 18 " +
       num(yl) + ")\">" + escape(p.ylabel) + "</text>\n";
}

/// The dashed reference lines, labelled.
void referenceLines(std::string& s, const Panel& p, const Box& b) {
  for (const auto& l : p.lines) {
    if (!std::isfinite(l.value)) continue;
    const bool h = l.horizontal;
    const double v = h ? b.py(l.value) : b.px(l.value);
    s += "<line x1=\"" + num(h ? b.x0 : v) + "\" y1=\"" + num(h ? v : b.y0) + "\" x2=\"" + num(h ? b.x0 + b.w : v) +
         "\" y2=\"" + num(h ? v : b.y0 + b.h) + "\" stroke=\"" + l.color +
         "\" stroke-width=\"1.2\" stroke-dasharray=\"6 4\"/>\n";
    if (!l.label.empty())
      s += "<text x=\"" + num(h ? b.x0 + 4 : v + 3) + "\" y=\"" + num(h ? v - 3 : b.y0 + 12) + "\" font-size=\"10\" fill=\"" +
           l.color + "\">" + escape(l.label) + "</text>\n";
  }
}

/// One series: markers, or a path broken where a point is not finite.
void series(std::string& s, const Series& se, const Box& b) {
  const std::size_t n = std::min(se.x.size(), se.y.size());
  if (se.markers) {
    for (std::size_t i = 0; i < n; ++i)
      if (std::isfinite(se.x[i]) && std::isfinite(se.y[i]))
        s += "<circle cx=\"" + num(b.px(se.x[i])) + "\" cy=\"" + num(b.py(se.y[i])) + "\" r=\"4\" fill=\"" +
             se.color + "\"/>\n";
    return;
  }
  std::string d;
  bool pen = false;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(se.x[i]) || !std::isfinite(se.y[i])) {
      pen = false;
      continue;
    }
    d += pen ? " L" : " M";
    d += num(b.px(se.x[i])) + " " + num(b.py(se.y[i]));
    pen = true;
  }
  if (d.empty()) return;
  s += "<path d=\"" + d.substr(1) + "\" fill=\"none\" stroke=\"" + se.color + "\" stroke-width=\"" + num(se.width) +
       "\" stroke-linejoin=\"round\"" + (se.dashed ? " stroke-dasharray=\"5 3\"" : "") + "/>\n";
}

// Legend: one row above the panel, right-aligned, so it never hides data.
void legend(std::string& s, const Panel& p, const Box& b) {
  std::vector<const Series*> entries;
  for (const auto& se : p.series)
    if (!se.label.empty()) entries.push_back(&se);
  double lx = b.x0 + b.w;
  for (auto it = entries.rbegin(); it != entries.rend(); ++it) {
    const Series& e = **it;
    lx -= 34 + 5.6 * static_cast<double>(e.label.size()) + 12;
    const double y = b.y0 - 12;
    if (e.markers)
      s += "<circle cx=\"" + num(lx + 14) + "\" cy=\"" + num(y) + "\" r=\"4\" fill=\"" + e.color + "\"/>\n";
    else
      s += "<line x1=\"" + num(lx + 2) + "\" y1=\"" + num(y) + "\" x2=\"" + num(lx + 26) + "\" y2=\"" + num(y) +
           "\" stroke=\"" + e.color + "\" stroke-width=\"2\"" + (e.dashed ? " stroke-dasharray=\"5 3\"" : "") + "/>\n";
    s += "<text x=\"" + num(lx + 31) + "\" y=\"" + num(y + 4) + "\" font-size=\"11\">" + escape(e.label) + "</text>\n";
  }
}

/// Panel pi in the pixel area b: title, grid, frame, data (clipped), legend.
void panel(std::string& s, const Panel& p, std::size_t pi, Box b) {
  dataRange(p, b);
  const std::string clip = "clip" + std::to_string(pi);
  s += "<defs><clipPath id=\"" + clip + "\"><rect x=\"" + num(b.x0) + "\" y=\"" + num(b.y0) + "\" width=\"" +
       num(b.w) + "\" height=\"" + num(b.h) + "\"/></clipPath></defs>\n";
  s += "<text x=\"" + num(b.x0) + "\" y=\"" + num(b.y0 - 28) + "\" font-size=\"13\">" + escape(p.title) + "</text>\n";
  gridAndTicks(s, b);
  frameAndLabels(s, p, b);
  // Data.
  s += "<g clip-path=\"url(#" + clip + ")\">\n";
  referenceLines(s, p, b);
  for (const auto& se : p.series) series(s, se, b);
  s += "</g>\n";
  legend(s, p, b);
}

}  // namespace

std::string render(const std::vector<Panel>& panels, const std::string& title, double width, double panel_height) {
  const double left = 78, right = 24, top = 34, gap_top = 44, bottom = 44;
  const double height = top + static_cast<double>(panels.size()) * (panel_height + gap_top + bottom);
  std::string s;
  s += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  s += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(width) + "\" height=\"" + num(height) +
       "\" viewBox=\"0 0 " + num(width) + " " + num(height) + "\" font-family=\"DejaVu Sans, Arial, sans-serif\">\n";
  s += "<rect x=\"0\" y=\"0\" width=\"" + num(width) + "\" height=\"" + num(height) + "\" fill=\"white\"/>\n";
  s += "<text x=\"" + num(width / 2) + "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\" font-weight=\"bold\">" +
       escape(title) + "</text>\n";
  for (std::size_t pi = 0; pi < panels.size(); ++pi) {
    Box b{};
    b.x0 = left;
    b.y0 = top + static_cast<double>(pi) * (panel_height + gap_top + bottom) + gap_top;
    b.w = width - left - right;
    b.h = panel_height;
    panel(s, panels[pi], pi, b);
  }
  s += "</svg>\n";
  return s;
}

}  // namespace sca::runner::svg
