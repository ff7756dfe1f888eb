#include "devices/platform/svg.hpp"

#include <cstdio>
#include <fstream>

namespace labseq::platform {
namespace {

class Writer {
 public:
  Writer(const Box& box, double scale) : box_(box), s_(scale) {}
  double X(double x) const { return (x - box_.lo.x()) * s_; }
  double Y(double y) const { return (box_.hi.y() - y) * s_; }  // SVG y grows downwards
  void polygon(const Polygon& p, const char* style) {
    out_ += "<polygon points=\"";
    for (const Vec2& v : p) point(v);
    out_ += "\" style=\"" + std::string(style) + "\"/>\n";
  }
  void polyline(const std::vector<Vec2>& p, const char* style) {
    out_ += "<polyline points=\"";
    for (const Vec2& v : p) point(v);
    out_ += "\" style=\"fill:none;" + std::string(style) + "\"/>\n";
  }
  void line(const Vec2& a, const Vec2& b, const char* style) {
    fmt("<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" style=\"%s\"/>\n", X(a.x()), Y(a.y()), X(b.x()), Y(b.y()), style);
  }
  void circle(const Vec2& c, double rPx, const char* style) {
    fmt("<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\" style=\"%s\"/>\n", X(c.x()), Y(c.y()), rPx, style);
  }
  void text(const Vec2& p, const std::string& t, const char* style) {
    fmt("<text x=\"%.1f\" y=\"%.1f\" style=\"%s\">", X(p.x()) + 4, Y(p.y()) - 4, style);
    out_ += t + "</text>\n";
  }
  template <class... A>
  void fmt(const char* f, A... a) {
    char buf[512];
    std::snprintf(buf, sizeof buf, f, a...);
    out_ += buf;
  }
  std::string& out() { return out_; }

 private:
  void point(const Vec2& v) { fmt("%.1f,%.1f ", X(v.x()), Y(v.y())); }
  Box box_;
  double s_;
  std::string out_;
};

}  // namespace

std::string renderSvg(const SvgScene& sc) {
  Box box;
  if (sc.map)
    for (const Obstacle& o : sc.map->obstacles())
      for (const Vec2& v : o.polygon) box.add(v);
  if (sc.planner)
    for (const Polygon& p : sc.planner->expanded())
      for (const Vec2& v : p) box.add(v);
  for (const Path& p : sc.paths)
    for (const Vec2& v : p.points) box.add(v);
  if (box.lo.x() > box.hi.x()) box = {{0, 0}, {1, 1}};
  box.lo -= Vec2(0.2, 0.2);
  box.hi += Vec2(0.2, 0.2);
  Writer w(box, sc.pixelsPerMetre);
  w.fmt("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\">\n",
        (box.hi.x() - box.lo.x()) * sc.pixelsPerMetre, (box.hi.y() - box.lo.y()) * sc.pixelsPerMetre);
  w.out() += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  if (sc.planner) {
    for (const Polygon& p : sc.planner->expanded()) w.polygon(p, "fill:#dde6f5;stroke:#8aa3d1;stroke-width:1");
    if (sc.tangentGraph)
      for (const auto& [a, b] : sc.planner->edges())
        w.line(sc.planner->vertices()[static_cast<size_t>(a)], sc.planner->vertices()[static_cast<size_t>(b)],
               "stroke:#b0b0b0;stroke-width:0.5");
  }
  if (sc.map) {
    for (const Obstacle& o : sc.map->obstacles()) w.polygon(o.polygon, "fill:#555;stroke:#222;stroke-width:1");
    for (const Reflector& r : sc.map->reflectors()) w.circle(r.position, 4, "fill:#f0c000;stroke:#806000");
    for (const Station& s : sc.map->stations()) {
      const Vec2 p = s.pose.position(), h = p + 0.25 * Vec2(std::cos(s.pose.phi), std::sin(s.pose.phi));
      w.circle(p, 5, "fill:none;stroke:#090;stroke-width:2");
      w.line(p, h, "stroke:#090;stroke-width:2");
      w.text(p, s.name, "font:12px sans-serif;fill:#060");
    }
  }
  for (const Path& p : sc.paths) {
    w.polyline(p.points, "stroke:#d00;stroke-width:2");
    if (!p.points.empty()) {
      w.text(p.points.front(), "S", "font:bold 14px sans-serif;fill:#d00");
      w.text(p.points.back(), "G", "font:bold 14px sans-serif;fill:#d00");
    }
  }
  auto trajectory = [&](const std::vector<Pose2>& t, const char* style) {
    std::vector<Vec2> pts;
    for (const Pose2& p : t) pts.push_back(p.position());
    if (!pts.empty()) w.polyline(pts, style);
  };
  trajectory(sc.truth, "stroke:#000;stroke-width:1");
  trajectory(sc.estimate, "stroke:#07f;stroke-width:1;stroke-dasharray:4,2");
  w.out() += "</svg>\n";
  return w.out();
}

Result<> writeSvg(const std::string& file, const SvgScene& scene) {
  std::ofstream out(file);
  if (!out) return Error{ErrorCode::Io, "cannot write SVG '" + file + "'"};
  out << renderSvg(scene);
  if (!out) return Error{ErrorCode::Io, "error writing SVG '" + file + "'"};
  return {};
}

}  // namespace labseq::platform
