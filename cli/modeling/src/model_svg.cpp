// SVG drawing of the collision model (see model_svg.hpp). The orthographic
// projection of a capsule is the 2-D stadium of its projected segment with the
// same radius, so each primitive is one closed path.
#include <sca/control/kinematics.hpp>
#include <sca/modeling/model_svg.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace sca::modeling {
using namespace control;  // the robot types (KinematicModel, Vec3, ...) of sca::control
namespace {

using Vec2 = Eigen::Vector2d;

struct View {
  const char* label;
  int u_axis;      ///< world axis drawn to the right
  double u_sign;
  int depth_axis;  ///< world axis pointing towards the viewer
  double depth_sign;
};

// Front: the viewer stands at +x looking along -x, so the robot's left (+y) is on the right.
// Side: the viewer stands at -y looking along +y, so forward (+x) is on the right.
const View kViews[2] = {{"front (looking along -x)", 1, 1.0, 0, 1.0},
                        {"side (looking along +y)", 0, 1.0, 1, -1.0}};

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

std::string escapeXml(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string colourOf(int link) {
  // Golden-angle hues: neighbouring links get clearly different colours.
  const double hue = std::fmod(37.0 + 360.0 * static_cast<double>(link) * 0.618033988749895, 360.0);
  return "hsl(" + fmt(hue) + ",55%,55%)";
}

/// Closed path of a stadium (a, b, r) in screen coordinates; quarter arcs keep the flags unambiguous.
std::string stadiumPath(const Vec2& a, const Vec2& b, double r) {
  std::ostringstream os;
  const Vec2 ab = b - a;
  if (ab.norm() < 1e-9) {
    os << "M" << fmt(a.x() - r) << "," << fmt(a.y()) << " A" << fmt(r) << "," << fmt(r) << " 0 1 0 "
       << fmt(a.x() + r) << "," << fmt(a.y()) << " A" << fmt(r) << "," << fmt(r) << " 0 1 0 "
       << fmt(a.x() - r) << "," << fmt(a.y()) << " Z";
    return os.str();
  }
  const Vec2 d = ab.normalized() * r;
  const Vec2 n(-d.y(), d.x());
  const int sweep = (n.x() * d.y() - n.y() * d.x()) > 0 ? 1 : 0;
  auto pt = [](const Vec2& p) { return fmt(p.x()) + "," + fmt(p.y()); };
  auto arc = [&](const Vec2& to) { return " A" + fmt(r) + "," + fmt(r) + " 0 0 " + std::to_string(sweep) + " " + pt(to); };
  os << "M" << pt(a + n) << " L" << pt(b + n) << arc(b + d) << arc(b - n) << " L" << pt(a - n) << arc(a - d)
     << arc(a + n) << " Z";
  return os.str();
}

struct Shape {
  double depth;  ///< towards the viewer: drawn last when largest
  std::string svg;
};

}  // namespace

std::string modelSvg(const RobotDescription& robot, const VecX& q, const std::string& title) {
  const KinematicModel& kin = robot.kin;
  if (q.size() != kin.nq)
    throw std::invalid_argument("modelSvg: q has " + std::to_string(q.size()) + " entries, the model " +
                                std::to_string(kin.nq));
  KinematicData data(kin);
  forwardKinematics(kin, q, data);
  const collision::CollisionModel& cm = robot.collision;

  // Posed primitives of both layers; bounding box over all of them.
  struct Posed {
    Vec3 p0, p1;
    double r;
    int link;
    bool fine;
    bool fill;  ///< filled: fine primitives, and coarse ones of links without a fine layer
    std::string name;
  };
  std::vector<Posed> posed;
  auto add = [&](const collision::Primitive& p, bool fine, bool fill) {
    const Pose& X = data.X_WL[static_cast<std::size_t>(p.link)];
    posed.push_back({X * p.p0_L, X * p.p1_L, p.radius, p.link, fine, fill, p.name});
  };
  std::vector<char> has_fine(static_cast<std::size_t>(kin.link_names.size()), 0);
  for (const auto& p : cm.fine)
    if (p.link >= 0 && p.link < static_cast<int>(has_fine.size())) has_fine[static_cast<std::size_t>(p.link)] = 1;
  for (const auto& p : cm.coarse) add(p, false, !has_fine[static_cast<std::size_t>(p.link)]);
  for (const auto& p : cm.fine) add(p, true, true);

  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Posed& p : posed) {
    lo = lo.cwiseMin(p.p0.cwiseMin(p.p1) - Vec3::Constant(p.r));
    hi = hi.cwiseMax(p.p0.cwiseMax(p.p1) + Vec3::Constant(p.r));
  }
  if (posed.empty()) lo = hi = Vec3::Zero();
  lo.z() = std::min(lo.z(), 0.0);  // keep the ground in view

  const double scale = 400.0;  // px per m
  const double margin = 40.0, header = 50.0, footer = 56.0;
  double panel_w[2];
  for (int v = 0; v < 2; ++v) panel_w[v] = (hi[kViews[v].u_axis] - lo[kViews[v].u_axis]) * scale + 2 * margin;
  const double panel_h = (hi.z() - lo.z()) * scale + 2 * margin;
  const double width = panel_w[0] + panel_w[1], height = header + panel_h + footer;

  std::ostringstream svg;
  svg << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << fmt(width) << "\" height=\"" << fmt(height)
      << "\" viewBox=\"0 0 " << fmt(width) << " " << fmt(height) << "\" font-family=\"sans-serif\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << "<text x=\"" << fmt(width / 2) << "\" y=\"24\" font-size=\"18\" text-anchor=\"middle\">" << escapeXml(title)
      << "</text>\n";
  double x0 = 0.0;
  for (int v = 0; v < 2; ++v) {
    const View& view = kViews[v];
    const double u_lo = view.u_sign > 0 ? lo[view.u_axis] : -hi[view.u_axis];
    auto screen = [&](const Vec3& p) {
      return Vec2(x0 + margin + (view.u_sign * p[view.u_axis] - u_lo) * scale,
                  header + margin + (hi.z() - p.z()) * scale);
    };
    const double ground_y = screen(Vec3::Zero()).y();
    svg << "<g id=\"view" << v << "\">\n"
        << "<text x=\"" << fmt(x0 + panel_w[v] / 2) << "\" y=\"" << fmt(header + 12) << "\" font-size=\"14\" "
        << "text-anchor=\"middle\">" << view.label << "</text>\n"
        << "<line x1=\"" << fmt(x0 + 10) << "\" y1=\"" << fmt(ground_y) << "\" x2=\"" << fmt(x0 + panel_w[v] - 10)
        << "\" y2=\"" << fmt(ground_y) << "\" stroke=\"#888\" stroke-width=\"1.5\"/>\n";
    std::vector<Shape> shapes;
    for (const Posed& p : posed) {
      const std::string colour = colourOf(p.link);
      const std::string d = stadiumPath(screen(p.p0), screen(p.p1), p.r * scale);
      const double depth = view.depth_sign * 0.5 * (p.p0 + p.p1)[view.depth_axis];
      std::string s = "<path d=\"" + d + "\" ";
      if (p.fill)
        s += "fill=\"" + colour + "\" fill-opacity=\"" + (p.fine ? "0.85" : "0.45") + "\" stroke=\"" + colour +
             "\" stroke-width=\"1\"";
      else
        s += "fill=\"none\" stroke=\"#333\" stroke-width=\"1\" stroke-dasharray=\"5,3\"";
      const std::string label = kin.link_names[static_cast<std::size_t>(p.link)] + (p.name.empty() ? "" : "/" + p.name) +
                                (p.fine ? " (fine)" : " (coarse)");
      s += "><title>" + escapeXml(label) + "</title></path>\n";
      // Outlines sit on top of every fill; fills ordered far to near (painter's algorithm).
      shapes.push_back({p.fill ? depth : depth + 1e6, s});
    }
    std::stable_sort(shapes.begin(), shapes.end(), [](const Shape& a, const Shape& b) { return a.depth < b.depth; });
    for (const Shape& s : shapes) svg << s.svg;
    svg << "</g>\n";
    x0 += panel_w[v];
  }
  // Scale bar and legend, one line each.
  const double yb = height - 36;
  svg << "<line x1=\"20\" y1=\"" << fmt(yb) << "\" x2=\"" << fmt(20 + 0.5 * scale) << "\" y2=\"" << fmt(yb)
      << "\" stroke=\"black\" stroke-width=\"3\"/>\n"
      << "<text x=\"" << fmt(28 + 0.5 * scale) << "\" y=\"" << fmt(yb + 5) << "\" font-size=\"13\">0.5 m</text>\n"
      << "<text x=\"20\" y=\"" << fmt(height - 12) << "\" font-size=\"13\">"
      << "filled: fine layer (coarse where a segment has no fine layer); dashed outline: coarse layer</text>\n"
      << "</svg>\n";
  return svg.str();
}

}  // namespace sca::modeling
