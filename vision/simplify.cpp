#include "vision/simplify.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "vision/finite_point.hpp"
#include "vision/opencv_error.hpp"
#include "vision/simplify_deviation.hpp"

namespace procam::vision {
namespace {

// A quadtree leaf: the pixels [x0, x0 + sx] x [y0, y0 + sy] (sx, sy cells, corners shared with
// the neighbours).
struct Leaf {
  int x0 = 0, y0 = 0, sx = 1, sy = 1;
  bool regular = true;  // every pixel valid and joined to its 4-neighbours inside the leaf
  int diagonal = 0;     // 0: top-left to bottom-right, 1: top-right to bottom-left
  bool dead = false;
};

using Tri = std::array<cv::Point, 3>;

// The triangles of the 2x2 cell with top-left pixel (x, y): those whose three pixels are valid
// and pairwise on one surface, on the diagonal that keeps more of them (the shorter diagonal on a
// tie, which is the better-shaped pair in 3D).
std::vector<Tri> cellTriangles(const cv::Mat& P, int x, int y, double pitch, double factor) {
  const cv::Point a(x, y), b(x + 1, y), c(x, y + 1), d(x + 1, y + 1);
  auto pt = [&](cv::Point p) { return P.at<cv::Vec3f>(p.y, p.x); };
  auto ok = [&](cv::Point p, cv::Point q) {
    const double s = (p.x != q.x && p.y != q.y) ? std::sqrt(2.0) : 1.0;
    return isFinitePoint(pt(p)) && isFinitePoint(pt(q)) &&
           sameSurface(pt(p), pt(q), pitch, factor * s);
  };
  auto tri = [&](cv::Point p, cv::Point q, cv::Point r) {
    return ok(p, q) && ok(q, r) && ok(r, p);
  };
  std::vector<Tri> d0, d1;
  if (tri(a, b, d)) d0.push_back({a, b, d});
  if (tri(a, d, c)) d0.push_back({a, d, c});
  if (tri(a, b, c)) d1.push_back({a, b, c});
  if (tri(b, d, c)) d1.push_back({b, d, c});
  if (d0.size() != d1.size()) return d0.size() > d1.size() ? d0 : d1;
  if (d0.empty()) return d0;
  auto len = [&](cv::Point p, cv::Point q) {
    return isFinitePoint(pt(p)) && isFinitePoint(pt(q)) ? cv::norm(pt(p) - pt(q)) : 1e300;
  };
  return len(a, d) <= len(b, c) ? d0 : d1;
}

// Counter-clockwise as the camera sees it: in image coordinates (y down) a negative signed area.
cv::Vec3i facing(const Tri& t, const cv::Vec3i& f) {
  const cv::Point a = t[0], b = t[1], c = t[2];
  const long long area =
      (long long)(b.x - a.x) * (c.y - a.y) - (long long)(b.y - a.y) * (c.x - a.x);
  return area > 0 ? cv::Vec3i(f[0], f[2], f[1]) : f;
}

class Simplifier {
 public:
  Simplifier(const cv::Mat& points, const SimplifyOptions& o, const LocalPlanes& planes)
      : P_(points), o_(o), w_(points.cols), h_(points.rows), pitch_(planes.pitch_rad) {
    cv::Mat invalid(P_.size(), CV_8U), hb(P_.size(), CV_8U, cv::Scalar(0)),
        vb(P_.size(), CV_8U, cv::Scalar(0)), feat(P_.size(), CV_8U, cv::Scalar(0));
    for (int y = 0; y < h_; ++y)
      for (int x = 0; x < w_; ++x) {
        const cv::Vec3f& p = at(x, y);
        const bool ok = isFinitePoint(p);
        invalid.at<uchar>(y, x) = ok ? 0 : 1;
        if (x + 1 < w_) hb.at<uchar>(y, x) = ok && joined(p, at(x + 1, y), 1.0) ? 0 : 1;
        if (y + 1 < h_) vb.at<uchar>(y, x) = ok && joined(p, at(x, y + 1), 1.0) ? 0 : 1;
        const float c = planes.curvature.at<float>(y, x);
        if (std::isfinite(c) && c > o_.curvature_threshold) {
          feat.at<uchar>(y, x) = 1;
          ++features_;
        }
      }
    cv::integral(invalid, s_invalid_, CV_32S);
    cv::integral(hb, s_hbreak_, CV_32S);
    cv::integral(vb, s_vbreak_, CV_32S);
    cv::integral(feat, s_feature_, CV_32S);
  }

  std::size_t features() const { return features_; }

  void run(TriangleMesh& mesh, int& rounds) {
    const int root = std::max(1, o_.max_block_px);
    for (int y = 0; y < h_ - 1; y += root)
      for (int x = 0; x < w_ - 1; x += root)
        refine({x, y, std::min(root, w_ - 1 - x), std::min(root, h_ - 1 - y)});
    report(0.5);
    // Leaves accepted alone may gain vertices of smaller neighbours on their edges; their final
    // triangulation is checked again, and leaves that fail are split, until none does.
    std::vector<std::vector<Tri>> tris;
    for (rounds = 1;; ++rounds) {
      markVertices();
      tris.assign(leaves_.size(), {});
      std::vector<std::size_t> failed;
      for (std::size_t i = 0; i < leaves_.size(); ++i)
        if (!triangulate(leaves_[i], tris[i])) failed.push_back(i);
      if (failed.empty()) break;
      for (std::size_t i : failed) {
        leaves_[i].dead = true;
        for (const Leaf& c : split(leaves_[i])) refine(c);
      }
      std::erase_if(leaves_, [](const Leaf& l) { return l.dead; });
    }
    report(0.8);
    std::vector<int> index(std::size_t(w_) * std::size_t(h_), -1);
    for (const auto& list : tris)
      for (const Tri& t : list) {
        cv::Vec3i f;
        for (int k = 0; k < 3; ++k) {
          const std::size_t id =
              std::size_t(t[std::size_t(k)].y) * std::size_t(w_) + std::size_t(t[std::size_t(k)].x);
          if (index[id] < 0) {
            index[id] = int(mesh.vertices.size());
            mesh.vertices.push_back(at(t[std::size_t(k)].x, t[std::size_t(k)].y));
            mesh.pixel.push_back(std::int32_t(id));
          }
          f[k] = index[id];
        }
        mesh.faces.push_back(facing(t, f));
      }
  }

 private:
  const cv::Vec3f& at(int x, int y) const { return P_.at<cv::Vec3f>(y, x); }
  cv::Vec3d atd(cv::Point p) const { return cv::Vec3d(at(p.x, p.y)); }
  bool joined(const cv::Vec3f& a, const cv::Vec3f& b, double scale) const {
    return isFinitePoint(a) && isFinitePoint(b) &&
           sameSurface(a, b, pitch_, o_.discontinuity_factor * scale);
  }
  void report(double f) const {
    if (o_.progress) o_.progress(f);
  }

  static int sum(const cv::Mat& s, int x0, int y0, int x1, int y1) {
    if (x1 < x0 || y1 < y0) return 0;
    return s.at<int>(y1 + 1, x1 + 1) - s.at<int>(y0, x1 + 1) - s.at<int>(y1 + 1, x0) +
           s.at<int>(y0, x0);
  }
  bool isRegular(const Leaf& l) const {
    const int x1 = l.x0 + l.sx, y1 = l.y0 + l.sy;
    return sum(s_invalid_, l.x0, l.y0, x1, y1) == 0 &&
           sum(s_hbreak_, l.x0, l.y0, x1 - 1, y1) == 0 &&
           sum(s_vbreak_, l.x0, l.y0, x1, y1 - 1) == 0;
  }
  bool hasFeature(const Leaf& l) const {
    return sum(s_feature_, l.x0, l.y0, l.x0 + l.sx, l.y0 + l.sy) > 0;
  }

  static std::vector<Leaf> split(const Leaf& l) {
    const int ax = l.sx > 1 ? l.sx / 2 : l.sx, ay = l.sy > 1 ? l.sy / 2 : l.sy;
    std::vector<Leaf> out;
    for (int j = 0; j < (l.sy > 1 ? 2 : 1); ++j)
      for (int i = 0; i < (l.sx > 1 ? 2 : 1); ++i) {
        Leaf c;
        c.x0 = l.x0 + i * ax;
        c.y0 = l.y0 + j * ay;
        c.sx = i == 0 ? ax : l.sx - ax;
        c.sy = j == 0 ? ay : l.sy - ay;
        out.push_back(c);
      }
    return out;
  }

  // Largest deviation of the leaf's points from its two corner triangles, stopping early once it
  // passes epsilon.
  double twoTriangleError(const Leaf& l, int diagonal) const {
    const cv::Point a(l.x0, l.y0), b(l.x0 + l.sx, l.y0), c(l.x0, l.y0 + l.sy),
        d(l.x0 + l.sx, l.y0 + l.sy);
    const cv::Vec3d A = atd(a), B = atd(b), C = atd(c), D = atd(d);
    double worst = 0;
    for (int v = 0; v <= l.sy; ++v)
      for (int u = 0; u <= l.sx; ++u) {
        const cv::Vec3d p(at(l.x0 + u, l.y0 + v));
        double e;
        if (diagonal == 0) {
          const long long s = (long long)v * l.sx - (long long)u * l.sy;  // < 0: above the diagonal
          const double e1 = s <= 0 ? pointTriangleDistance(p, A, B, D) : 1e300;
          const double e2 = s >= 0 ? pointTriangleDistance(p, A, D, C) : 1e300;
          e = std::min(e1, e2);
        } else {
          const long long s = (long long)u * l.sy + (long long)v * l.sx - (long long)l.sx * l.sy;
          const double e1 = s <= 0 ? pointTriangleDistance(p, A, B, C) : 1e300;
          const double e2 = s >= 0 ? pointTriangleDistance(p, B, D, C) : 1e300;
          e = std::min(e1, e2);
        }
        if (!(e <= o_.epsilon_mm)) return std::isfinite(e) ? e : 1e300;  // NaN fails too
        worst = std::max(worst, e);
      }
    return worst;
  }

  // The curvature pass and the distance pass, top-down: a leaf stays whole only if it is one
  // surface, holds no feature (unless already small), and its points are within epsilon.
  void refine(const Leaf& start) {
    std::vector<Leaf> stack{start};
    while (!stack.empty()) {
      Leaf l = stack.back();
      stack.pop_back();
      l.regular = isRegular(l);
      const bool minimal = l.sx == 1 && l.sy == 1;
      if (minimal) {
        l.diagonal = 0;
        leaves_.push_back(l);
        continue;
      }
      bool keep = l.regular;
      if (keep && std::max(l.sx, l.sy) > o_.feature_block_px && hasFeature(l)) keep = false;
      if (keep) {
        const double e0 = twoTriangleError(l, 0);
        if (e0 <= o_.epsilon_mm) {
          l.diagonal = 0;
        } else if (twoTriangleError(l, 1) <= o_.epsilon_mm) {
          l.diagonal = 1;
        } else {
          keep = false;
        }
      }
      if (keep) {
        leaves_.push_back(l);
        continue;
      }
      for (const Leaf& c : split(l)) stack.push_back(c);
    }
  }

  // Triangles of a broken minimal cell, by the same rule as the full-resolution mesh.
  std::vector<Tri> brokenCell(const Leaf& l) const {
    return cellTriangles(P_, l.x0, l.y0, pitch_, o_.discontinuity_factor);
  }

  void markVertices() {
    marks_.assign(std::size_t(w_) * std::size_t(h_), 0);
    auto mark = [&](cv::Point p) {
      marks_[std::size_t(p.y) * std::size_t(w_) + std::size_t(p.x)] = 1;
    };
    for (const Leaf& l : leaves_) {
      if (l.regular) {
        mark({l.x0, l.y0});
        mark({l.x0 + l.sx, l.y0});
        mark({l.x0, l.y0 + l.sy});
        mark({l.x0 + l.sx, l.y0 + l.sy});
      } else {
        for (const Tri& t : brokenCell(l))
          for (const cv::Point& p : t) mark(p);
      }
    }
  }
  bool marked(int x, int y) const {
    return marks_[std::size_t(y) * std::size_t(w_) + std::size_t(x)] != 0;
  }

  // The largest deviation of the leaf's points from the nearest of `tris`.
  double trianglesError(const Leaf& l, const std::vector<Tri>& tris) {
    buffer_.assign(std::size_t(l.sx + 1) * std::size_t(l.sy + 1),
                   std::numeric_limits<double>::infinity());
    for (const Tri& t : tris) {
      const cv::Vec3d A = atd(t[0]), B = atd(t[1]), C = atd(t[2]);
      rasterTriangle(t[0], t[1], t[2], [&](int x, int y) {
        const std::size_t k = std::size_t(y - l.y0) * std::size_t(l.sx + 1) + std::size_t(x - l.x0);
        buffer_[k] = std::min(buffer_[k], pointTriangleDistance(atd({x, y}), A, B, C));
      });
    }
    double worst = 0;
    for (double e : buffer_) worst = std::isnan(e) ? 1e300 : std::max(worst, e);
    return worst;
  }

  // Final triangles of a leaf, given the vertices of its neighbours; false when no triangulation
  // keeps its points within epsilon (the leaf must be split).
  bool triangulate(const Leaf& l, std::vector<Tri>& out) {
    out.clear();
    if (!l.regular) {
      out = brokenCell(l);
      return true;
    }
    const cv::Point a(l.x0, l.y0), b(l.x0 + l.sx, l.y0), c(l.x0, l.y0 + l.sy),
        d(l.x0 + l.sx, l.y0 + l.sy);
    // Vertices on each edge, corners excluded, in walking order a -> b -> d -> c -> a.
    std::array<std::vector<cv::Point>, 4> edge;
    for (int x = l.x0 + 1; x < l.x0 + l.sx; ++x)
      if (marked(x, l.y0)) edge[0].push_back({x, l.y0});
    for (int y = l.y0 + 1; y < l.y0 + l.sy; ++y)
      if (marked(l.x0 + l.sx, y)) edge[1].push_back({l.x0 + l.sx, y});
    for (int x = l.x0 + l.sx - 1; x > l.x0; --x)
      if (marked(x, l.y0 + l.sy)) edge[2].push_back({x, l.y0 + l.sy});
    for (int y = l.y0 + l.sy - 1; y > l.y0; --y)
      if (marked(l.x0, y)) edge[3].push_back({l.x0, y});
    if (edge[0].empty() && edge[1].empty() && edge[2].empty() && edge[3].empty()) {
      if (l.diagonal == 0)
        out = {{a, b, d}, {a, d, c}};
      else
        out = {{a, b, c}, {b, d, c}};
      return true;  // checked when the leaf was accepted
    }
    const std::array<cv::Point, 4> corner{a, b, d, c};
    std::vector<cv::Point> ring;  // closed walk
    for (int k = 0; k < 4; ++k) {
      ring.push_back(corner[std::size_t(k)]);
      ring.insert(ring.end(), edge[std::size_t(k)].begin(), edge[std::size_t(k)].end());
    }
    // A fan from a corner whose two edges have no extra vertices joins every other vertex.
    for (int k = 0; k < 4; ++k) {
      const int before = (k + 3) % 4;
      if (!edge[std::size_t(k)].empty() || !edge[std::size_t(before)].empty()) continue;
      std::vector<Tri> fan;
      const cv::Point apex = corner[std::size_t(k)];
      for (std::size_t i = 0; i < ring.size(); ++i) {
        const cv::Point p = ring[i], q = ring[(i + 1) % ring.size()];
        if (p == apex || q == apex) continue;
        fan.push_back({apex, p, q});
      }
      if (trianglesError(l, fan) <= o_.epsilon_mm) {
        out = std::move(fan);
        return true;
      }
    }
    std::vector<Tri> alt;
    if (l.sx >= 2 && l.sy >= 2) {
      const cv::Point centre(l.x0 + l.sx / 2, l.y0 + l.sy / 2);
      for (std::size_t i = 0; i < ring.size(); ++i)
        alt.push_back({centre, ring[i], ring[(i + 1) % ring.size()]});
    } else {
      // A strip one cell wide: zip its two long sides together.
      std::vector<cv::Point> s0, s1;
      if (l.sx == 1) {
        for (int y = l.y0; y <= l.y0 + l.sy; ++y) {
          if (y == l.y0 || y == l.y0 + l.sy || marked(l.x0, y)) s0.push_back({l.x0, y});
          if (y == l.y0 || y == l.y0 + l.sy || marked(l.x0 + 1, y)) s1.push_back({l.x0 + 1, y});
        }
      } else {
        for (int x = l.x0; x <= l.x0 + l.sx; ++x) {
          if (x == l.x0 || x == l.x0 + l.sx || marked(x, l.y0)) s0.push_back({x, l.y0});
          if (x == l.x0 || x == l.x0 + l.sx || marked(x, l.y0 + 1)) s1.push_back({x, l.y0 + 1});
        }
      }
      auto pos = [&](cv::Point p) { return l.sx == 1 ? p.y : p.x; };
      std::size_t i = 0, j = 0;
      while (i + 1 < s0.size() || j + 1 < s1.size()) {
        const bool advance0 =
            j + 1 >= s1.size() || (i + 1 < s0.size() && pos(s0[i + 1]) <= pos(s1[j + 1]));
        if (advance0) {
          alt.push_back({s0[i], s1[j], s0[i + 1]});
          ++i;
        } else {
          alt.push_back({s0[i], s1[j], s1[j + 1]});
          ++j;
        }
      }
    }
    if (trianglesError(l, alt) <= o_.epsilon_mm) {
      out = std::move(alt);
      return true;
    }
    return false;
  }

  const cv::Mat& P_;
  const SimplifyOptions& o_;
  int w_, h_;
  double pitch_;
  std::size_t features_ = 0;
  cv::Mat s_invalid_, s_hbreak_, s_vbreak_, s_feature_;
  std::vector<Leaf> leaves_;
  std::vector<std::uint8_t> marks_;
  std::vector<double> buffer_;
};

}  // namespace

std::expected<SimplifyResult, std::string> simplifyPointMap(const cv::Mat& points,
                                                            const SimplifyOptions& o) {
  if (points.empty() || points.type() != CV_32FC3)
    return std::unexpected("simplify: point map is " +
                           std::string(points.empty() ? "empty" : "not CV_32FC3") +
                           ", expected a 3-channel float organised map");
  if (points.cols < 2 || points.rows < 2)
    return std::unexpected("simplify: point map is " + std::to_string(points.cols) + "x" +
                           std::to_string(points.rows) + ", expected at least 2x2");
  if (!(o.epsilon_mm > 0) || !std::isfinite(o.epsilon_mm))
    return std::unexpected("simplify: epsilon " + std::to_string(o.epsilon_mm) +
                           " mm, expected a positive length");
  if (o.max_block_px < 1 || o.feature_block_px < 1 || !(o.discontinuity_factor > 0))
    return std::unexpected("simplify: block sizes and discontinuity factor must be positive");
  try {
    if (o.progress) o.progress(0.0);
    LocalPlaneOptions po = o.planes;
    po.discontinuity_factor = o.discontinuity_factor;
    const LocalPlanes planes = fitLocalPlanes(points, po);
    if (!(planes.pitch_rad > 0))
      return std::unexpected(
          "simplify: point map has no two adjacent valid points (empty or NaN-only map)");
    if (o.progress) o.progress(0.2);
    SimplifyResult r;
    Simplifier s(points, o, planes);
    s.run(r.mesh, r.stats.rounds);
    r.stats.feature_points = s.features();
    DeviationReport dev = measureDeviation(points, r.mesh);
    r.stats.points_in = dev.points;
    r.stats.vertices_out = r.mesh.vertices.size();
    r.stats.triangles_out = r.mesh.faces.size();
    r.stats.uncovered = dev.points - dev.covered;
    r.stats.elimination =
        dev.points ? 1.0 - double(r.stats.vertices_out) / double(dev.points) : 0.0;
    r.stats.max_deviation_mm = dev.max_mm;
    r.stats.rms_deviation_mm = dev.rms_mm;
    r.deviation = std::move(dev.per_pixel);
    if (o.progress) o.progress(1.0);
    return r;
  } catch (const cv::Exception& e) {
    return std::unexpected("simplify: " + openCvRefusal(e));
  }
}

TriangleMesh organisedMesh(const cv::Mat& points, double factor) {
  TriangleMesh mesh;
  if (points.empty() || points.type() != CV_32FC3 || points.cols < 2 || points.rows < 2)
    return mesh;
  const double pitch = estimatePixelPitch(points);
  if (!(pitch > 0)) return mesh;
  const int w = points.cols;
  std::vector<int> index(std::size_t(w) * std::size_t(points.rows), -1);
  for (int y = 0; y + 1 < points.rows; ++y)
    for (int x = 0; x + 1 < w; ++x)
      for (const Tri& t : cellTriangles(points, x, y, pitch, factor)) {
        cv::Vec3i f;
        for (int k = 0; k < 3; ++k) {
          const cv::Point p = t[std::size_t(k)];
          const std::size_t id = std::size_t(p.y) * std::size_t(w) + std::size_t(p.x);
          if (index[id] < 0) {
            index[id] = int(mesh.vertices.size());
            mesh.vertices.push_back(points.at<cv::Vec3f>(p.y, p.x));
            mesh.pixel.push_back(std::int32_t(id));
          }
          f[k] = index[id];
        }
        mesh.faces.push_back(facing(t, f));
      }
  return mesh;
}

}  // namespace procam::vision
