#include "tessellation.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace prime::render {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMiterLimit = 4.0;  // as SVG's default stroke-miterlimit

PixelPoint add(PixelPoint a, PixelPoint b) { return {a.x + b.x, a.y + b.y}; }
PixelPoint sub(PixelPoint a, PixelPoint b) { return {a.x - b.x, a.y - b.y}; }
PixelPoint scale(PixelPoint a, double s) { return {a.x * s, a.y * s}; }
double dot(PixelPoint a, PixelPoint b) { return a.x * b.x + a.y * b.y; }
double cross(PixelPoint a, PixelPoint b) { return a.x * b.y - a.y * b.x; }
double length(PixelPoint a) { return std::hypot(a.x, a.y); }
PixelPoint unit(PixelPoint a) {
  const double l = length(a);
  return l > 0.0 ? scale(a, 1.0 / l) : PixelPoint{1.0, 0.0};
}
PixelPoint normal_of(PixelPoint u) { return {-u.y, u.x}; }

// Segments of an arc of this radius so that the chord stays within a quarter pixel.
int arc_steps(double radius, double angle) {
  const double step = radius > 0.25 ? 2.0 * std::acos(std::max(-1.0, 1.0 - 0.25 / radius)) : kPi / 2;
  return std::clamp(static_cast<int>(std::ceil(angle / std::max(step, 1e-3))), 1, 64);
}

// Fan from `centre` sweeping from direction `from` by `angle` radians (sign gives the sense).
void fan(TriangleMesh& mesh, PixelPoint centre, double radius, PixelPoint from, double angle) {
  const int steps = arc_steps(radius, std::abs(angle));
  const double a0 = std::atan2(from.y, from.x);
  PixelPoint prev = add(centre, scale(from, radius));
  for (int i = 1; i <= steps; ++i) {
    const double a = a0 + angle * i / steps;
    const PixelPoint next{centre.x + radius * std::cos(a), centre.y + radius * std::sin(a)};
    mesh.triangle(centre, prev, next);
    prev = next;
  }
}

std::vector<PixelPoint> without_repeats(const std::vector<PixelPoint>& points, bool closed) {
  std::vector<PixelPoint> out;
  out.reserve(points.size());
  for (const auto& p : points)
    if (out.empty() || length(sub(p, out.back())) > 1e-6) out.push_back(p);
  if (closed)
    while (out.size() > 1 && length(sub(out.front(), out.back())) <= 1e-6) out.pop_back();
  return out;
}

void join(TriangleMesh& mesh, PixelPoint p, PixelPoint u_in, PixelPoint u_out, double half, LineJoin style) {
  const double turn = cross(u_in, u_out);
  const double cosine = std::clamp(dot(u_in, u_out), -1.0, 1.0);
  if (std::abs(turn) < 1e-9 && cosine > 0.0) return;  // straight on
  const double side = turn > 0.0 ? -1.0 : 1.0;         // the outer side of the turn
  const PixelPoint n_in = scale(normal_of(u_in), side), n_out = scale(normal_of(u_out), side);
  const PixelPoint a = add(p, scale(n_in, half)), b = add(p, scale(n_out, half));
  if (style == LineJoin::Round) {
    const double sweep = std::acos(std::clamp(dot(n_in, n_out), -1.0, 1.0));
    fan(mesh, p, half, n_in, cross(n_in, n_out) >= 0.0 ? sweep : -sweep);
    return;
  }
  if (style == LineJoin::Miter) {
    const PixelPoint bisector = add(n_in, n_out);
    const double bl = length(bisector);
    if (bl > 1e-9) {
      const PixelPoint m = scale(bisector, 1.0 / bl);
      const double miter = half / std::max(dot(m, n_in), 1e-9);
      if (miter <= kMiterLimit * half) {
        const PixelPoint tip = add(p, scale(m, miter));
        mesh.triangle(p, a, tip);
        mesh.triangle(p, tip, b);
        return;
      }
    }
  }
  mesh.triangle(p, a, b);
}

void cap_end(TriangleMesh& mesh, PixelPoint p, PixelPoint outward, double half, LineCap cap) {
  if (cap == LineCap::Round) fan(mesh, p, half, normal_of(outward), -kPi);
}

}  // namespace

void TriangleMesh::triangle(PixelPoint a, PixelPoint b, PixelPoint c) { triangle(vertex(a), vertex(b), vertex(c)); }

std::uint32_t TriangleMesh::textured_vertex(PixelPoint p, float u, float v) {
  vertices_.push_back(
      {static_cast<float>(p.x), static_cast<float>(p.y), depth_, {colour_.r, colour_.g, colour_.b, colour_.a}, u, v});
  return static_cast<std::uint32_t>(vertices_.size() - 1);
}

std::uint32_t TriangleMesh::vertex(PixelPoint p) {
  vertices_.push_back({static_cast<float>(p.x), static_cast<float>(p.y), depth_, {colour_.r, colour_.g, colour_.b, colour_.a}});
  return static_cast<std::uint32_t>(vertices_.size() - 1);
}

std::vector<PixelPoint> simplify(const std::vector<PixelPoint>& points, double tolerance) {
  if (points.size() <= 2) return points;
  std::vector<std::uint8_t> keep(points.size(), 0);
  keep.front() = keep.back() = 1;
  std::vector<std::pair<std::size_t, std::size_t>> stack{{0, points.size() - 1}};
  while (!stack.empty()) {
    const auto [first, last] = stack.back();
    stack.pop_back();
    const PixelPoint a = points[first], d = sub(points[last], a);
    const double dl = length(d);
    double worst = -1.0;
    std::size_t worst_i = first;
    for (std::size_t i = first + 1; i < last; ++i) {
      const PixelPoint v = sub(points[i], a);
      // Distance to the chord; for a chord of zero length (a loop), to its end point.
      const double dist = dl > 1e-9 ? std::abs(cross(d, v)) / dl : length(v);
      if (dist > worst) {
        worst = dist;
        worst_i = i;
      }
    }
    // A vertex "behind" a short chord (a reversal) must stay even if close to the line.
    bool reverses = false;
    if (worst <= tolerance && dl > 1e-9)
      for (std::size_t i = first + 1; i < last && !reverses; ++i) {
        const double t = dot(sub(points[i], a), d) / (dl * dl);
        reverses = t < -tolerance / dl || t > 1.0 + tolerance / dl;
      }
    if (worst > tolerance || reverses) {
      if (reverses && worst <= tolerance) {
        // Keep the vertex farthest along or behind the chord.
        double far = -1.0;
        for (std::size_t i = first + 1; i < last; ++i) {
          const double t = dot(sub(points[i], a), d) / (dl * dl);
          const double out = std::max(-t, t - 1.0);
          if (out > far) {
            far = out;
            worst_i = i;
          }
        }
      }
      keep[worst_i] = 1;
      stack.push_back({first, worst_i});
      stack.push_back({worst_i, last});
    }
  }
  std::vector<PixelPoint> out;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (keep[i]) out.push_back(points[i]);
  return out;
}

namespace {

constexpr double kStripTurnCosine = 0.8660254037844387;  // cos 30 degrees

// One strip through pts[first..last], mitred at its interior vertices.
void strip(TriangleMesh& mesh, const std::vector<PixelPoint>& pts, std::size_t first, std::size_t last, double half,
           bool square_start, bool square_end) {
  std::uint32_t prev_left = 0, prev_right = 0;
  for (std::size_t i = first; i <= last; ++i) {
    PixelPoint offset, at = pts[i];
    if (i == first || i == last) {
      const PixelPoint u = i == first ? unit(sub(pts[i + 1], pts[i])) : unit(sub(pts[i], pts[i - 1]));
      offset = scale(normal_of(u), half);
      if (i == first && square_start) at = sub(at, scale(u, half));
      if (i == last && square_end) at = add(at, scale(u, half));
    } else {
      const PixelPoint n_in = normal_of(unit(sub(pts[i], pts[i - 1])));
      const PixelPoint n_out = normal_of(unit(sub(pts[i + 1], pts[i])));
      const PixelPoint m = unit(add(n_in, n_out));
      offset = scale(m, half / std::max(dot(m, n_in), 0.5));
    }
    const std::uint32_t left = mesh.vertex(add(at, offset)), right = mesh.vertex(sub(at, offset));
    if (i > first) {
      mesh.triangle(prev_left, prev_right, right);
      mesh.triangle(prev_left, right, left);
    }
    prev_left = left;
    prev_right = right;
  }
}

}  // namespace

void stroke_polyline(TriangleMesh& mesh, const std::vector<PixelPoint>& input, double width_px, LineJoin join_style,
                     LineCap cap, bool closed) {
  const Rgba colour = mesh.colour();
  if (width_px < 1.0) {
    mesh.set_colour(with_opacity(colour, width_px));
    width_px = 1.0;
  }
  const double half = 0.5 * width_px;
  std::vector<PixelPoint> pts = without_repeats(input, closed);
  if (pts.size() == 1) {
    // A zero-length stroke shows only its caps, as in SVG.
    if (cap == LineCap::Round) fill_circle(mesh, pts[0], half);
    if (cap == LineCap::Square) {
      const PixelPoint p = pts[0];
      mesh.triangle({p.x - half, p.y - half}, {p.x + half, p.y - half}, {p.x + half, p.y + half});
      mesh.triangle({p.x - half, p.y - half}, {p.x + half, p.y + half}, {p.x - half, p.y + half});
    }
  } else if (pts.size() >= 2) {
    const bool loop = closed && pts.size() >= 3;
    if (loop) pts.push_back(pts.front());  // the closing segment; its join is made below
    if (!loop) pts = simplify(pts, 0.1);
    // Strips between sharp vertices, each sharp vertex joined explicitly.
    std::size_t start = 0;
    for (std::size_t i = 1; i < pts.size(); ++i) {
      const bool end = i + 1 == pts.size();
      const bool sharp = !end && dot(unit(sub(pts[i], pts[i - 1])), unit(sub(pts[i + 1], pts[i]))) < kStripTurnCosine;
      if (!end && !sharp) continue;
      strip(mesh, pts, start, i, half, !loop && cap == LineCap::Square && start == 0,
            !loop && cap == LineCap::Square && end);
      if (sharp) join(mesh, pts[i], unit(sub(pts[i], pts[i - 1])), unit(sub(pts[i + 1], pts[i])), half, join_style);
      start = i;
    }
    if (loop) {
      join(mesh, pts[0], unit(sub(pts[0], pts[pts.size() - 2])), unit(sub(pts[1], pts[0])), half, join_style);
    } else {
      cap_end(mesh, pts.front(), unit(sub(pts[0], pts[1])), half, cap);
      cap_end(mesh, pts.back(), unit(sub(pts.back(), pts[pts.size() - 2])), half, cap);
    }
  }
  mesh.set_colour(colour);
}

void stroke_dashed(TriangleMesh& mesh, const std::vector<PixelPoint>& input, double width_px,
                   const std::vector<double>& dash_px, LineJoin join_style, LineCap cap, bool closed) {
  double period = 0.0;
  for (double d : dash_px) period += d;
  if (dash_px.empty() || period <= 1e-6) {
    stroke_polyline(mesh, input, width_px, join_style, cap, closed);
    return;
  }
  std::vector<double> pattern = dash_px;
  if (pattern.size() % 2 == 1) pattern.insert(pattern.end(), dash_px.begin(), dash_px.end());
  std::vector<PixelPoint> pts = input;
  if (closed && !pts.empty()) pts.push_back(pts.front());
  // A dash pattern far finer than the path would make millions of triangles: draw solid.
  double total = 0.0;
  for (std::size_t i = 1; i < pts.size(); ++i) total += length(sub(pts[i], pts[i - 1]));
  if (total / period > 20000.0) {
    stroke_polyline(mesh, input, width_px, join_style, cap, closed);
    return;
  }
  std::size_t phase = 0;
  double left = pattern[0];  // of the current dash or gap
  std::vector<PixelPoint> dash;
  bool on = true;
  if (!pts.empty()) dash.push_back(pts[0]);
  for (std::size_t i = 1; i < pts.size(); ++i) {
    PixelPoint a = pts[i - 1];
    const PixelPoint b = pts[i];
    double remaining = length(sub(b, a));
    const PixelPoint u = unit(sub(b, a));
    while (remaining > left) {
      a = add(a, scale(u, left));
      remaining -= left;
      if (on) {
        dash.push_back(a);
        stroke_polyline(mesh, dash, width_px, join_style, cap, false);
        dash.clear();
      } else {
        dash = {a};
      }
      on = !on;
      phase = (phase + 1) % pattern.size();
      left = pattern[phase];
    }
    left -= remaining;
    if (on) dash.push_back(b);
  }
  if (on && dash.size() >= 2) stroke_polyline(mesh, dash, width_px, join_style, cap, false);
}

void fill_circle(TriangleMesh& mesh, PixelPoint centre, double radius_px) {
  if (!(radius_px > 0.0)) return;
  fan(mesh, centre, radius_px, {1.0, 0.0}, 2.0 * kPi);
}

std::vector<std::array<std::size_t, 3>> triangulate(const std::vector<PixelPoint>& points) {
  std::vector<std::array<std::size_t, 3>> triangles;
  // Indices of distinct consecutive vertices.
  std::vector<std::size_t> ring;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!std::isfinite(points[i].x) || !std::isfinite(points[i].y)) return triangles;
    if (ring.empty() || length(sub(points[i], points[ring.back()])) > 1e-9) ring.push_back(i);
  }
  while (ring.size() > 1 && length(sub(points[ring.front()], points[ring.back()])) <= 1e-9) ring.pop_back();
  if (ring.size() < 3) return triangles;
  double area2 = 0.0;
  for (std::size_t i = 0; i < ring.size(); ++i) area2 += cross(points[ring[i]], points[ring[(i + 1) % ring.size()]]);
  if (std::abs(area2) < 1e-12) return triangles;
  const double orientation = area2 > 0.0 ? 1.0 : -1.0;

  const auto convexity = [&](std::size_t a, std::size_t b, std::size_t c) {
    return orientation * cross(sub(points[b], points[a]), sub(points[c], points[b]));
  };
  // Strictly inside; points on an edge do not block an ear, so touching vertices work.
  const auto inside = [&](std::size_t p, std::size_t a, std::size_t b, std::size_t c) {
    const PixelPoint q = points[p];
    const double d1 = orientation * cross(sub(points[b], points[a]), sub(q, points[a]));
    const double d2 = orientation * cross(sub(points[c], points[b]), sub(q, points[b]));
    const double d3 = orientation * cross(sub(points[a], points[c]), sub(q, points[c]));
    return d1 > 1e-12 && d2 > 1e-12 && d3 > 1e-12;
  };

  std::vector<std::size_t> next(ring.size()), prev(ring.size());
  for (std::size_t i = 0; i < ring.size(); ++i) {
    next[i] = (i + 1) % ring.size();
    prev[i] = (i + ring.size() - 1) % ring.size();
  }
  std::size_t remaining = ring.size();
  std::size_t current = 0, failures = 0;
  const auto remove = [&](std::size_t v) {
    next[prev[v]] = next[v];
    prev[next[v]] = prev[v];
    --remaining;
    failures = 0;
    current = next[v];
  };
  while (remaining > 3) {
    const std::size_t a = prev[current], b = current, c = next[current];
    const double turn = convexity(ring[a], ring[b], ring[c]);
    if (std::abs(turn) < 1e-12) {
      remove(b);  // collinear: no area to lose
      continue;
    }
    bool ear = turn > 0.0;
    if (ear) {
      for (std::size_t v = next[c]; v != a; v = next[v]) {
        const std::size_t p = ring[v];
        if (length(sub(points[p], points[ring[a]])) < 1e-9 || length(sub(points[p], points[ring[b]])) < 1e-9 ||
            length(sub(points[p], points[ring[c]])) < 1e-9)
          continue;
        if (inside(p, ring[a], ring[b], ring[c])) {
          ear = false;
          break;
        }
      }
    }
    if (ear || failures > remaining) {
      // After a full round without an ear the input is not simple: clip anyway, so the
      // loop always ends, and keep only triangles of the polygon's own orientation.
      if (turn > 0.0) triangles.push_back({ring[a], ring[b], ring[c]});
      remove(b);
      continue;
    }
    ++failures;
    current = next[current];
  }
  const std::size_t a = prev[current], b = current, c = next[current];
  if (convexity(ring[a], ring[b], ring[c]) > 1e-12) triangles.push_back({ring[a], ring[b], ring[c]});
  return triangles;
}

void fill_polygon(TriangleMesh& mesh, const std::vector<PixelPoint>& points) {
  for (const auto& t : triangulate(points)) mesh.triangle(points[t[0]], points[t[1]], points[t[2]]);
}

}  // namespace prime::render
