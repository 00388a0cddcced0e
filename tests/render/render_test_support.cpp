#include "tests/render/render_test_support.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>

namespace procam::render::test {

EglContext* sharedContext(std::string* why) {
  static std::string error;
  static std::unique_ptr<EglContext> ctx = [] {
    auto c = EglContext::create();
    if (!c) {
      error = c.error();
      return std::unique_ptr<EglContext>();
    }
    return std::move(*c);
  }();
  if (why != nullptr) *why = error;
  return ctx.get();
}

bool smallTestSizes() {
  static const bool small = kSanitized || std::getenv("PROCAM_RENDER_TEST_SMALL") != nullptr;
  return small;
}

Mesh quad(const glm::dvec3& origin, const glm::dvec3& u, const glm::dvec3& v, int n) {
  Mesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double s = double(i) / n, t = double(j) / n;
      m.positions.emplace_back(glm::vec3(origin + s * u + t * v));
      m.uvs.emplace_back(static_cast<float>(s), static_cast<float>(t));
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const auto a = static_cast<std::uint32_t>(j * (n + 1) + i);
      const auto b = a + 1, c = a + static_cast<std::uint32_t>(n + 1), d = c + 1;
      m.indices.insert(m.indices.end(), {a, b, d, a, d, c});
    }
  computeNormals(m);
  return m;
}

Mesh corner(double half_width, double depth, double height, int n) {
  Mesh m = quad({-half_width, 0, 0}, {2 * half_width, 0, 0}, {0, 0, depth}, n);
  appendMesh(m, quad({-half_width, 0, 0}, {2 * half_width, 0, 0}, {0, height, 0}, n));
  return m;
}

Mesh figure7(int n) {
  Mesh m = quad({-900, 0, 0}, {1800, 0, 0}, {0, 0, 900}, n);            // desk
  appendMesh(m, quad({-900, 0, 0}, {1800, 0, 0}, {0, 1100, 0}, n));     // wall
  appendMesh(m, quad({-350, 0, 260}, {700, 0, 0}, {0, 620, -250}, n));  // board: foot 260 mm out
  return m;
}

cv::Mat smoothPicture(cv::Size size, int seed) {
  cv::Mat img(size, CV_8UC3);
  const double k = 1.0 + 0.37 * seed;
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const double s = double(x) / size.width, t = double(y) / size.height;
      const double r = 0.5 + 0.3 * std::sin(2 * M_PI * (1.5 * s + 0.5 * t) * k);
      const double g = 0.25 + 0.5 * t + 0.15 * std::cos(2 * M_PI * (2.0 * t - s));
      const double b = 0.5 + 0.35 * std::sin(2 * M_PI * (s * t * 3.0 + 0.25 * k));
      img.at<cv::Vec3b>(y, x) =
          cv::Vec3b(cv::saturate_cast<uchar>(b * 255), cv::saturate_cast<uchar>(g * 255),
                    cv::saturate_cast<uchar>(r * 255));
    }
  return img;
}

PinholeView eyeAt(const glm::dvec3& position, const glm::dvec3& target, cv::Size size,
                  double horizontal_fov_deg) {
  return lookAtView(position, target, {0, -1, 0}, size, horizontal_fov_deg);
}

ProjectorSetup projectorAt(const glm::dvec3& position, const glm::dvec3& target, cv::Size size,
                           double horizontal_fov_deg) {
  const PinholeView v = eyeAt(position, target, size, horizontal_fov_deg);
  ProjectorSetup s;
  s.model.K = cv::Matx33d(v.fx, 0, v.cx, 0, v.fy, v.cy, 0, 0, 1);
  s.model.size = size;
  s.world_to_projector = poseOf(v);
  return s;
}

RayCaster::RayCaster(const Mesh& mesh) {
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const glm::dvec3 a(mesh.positions[mesh.indices[t]]), b(mesh.positions[mesh.indices[t + 1]]),
        c(mesh.positions[mesh.indices[t + 2]]);
    a_.push_back(a);
    e1_.push_back(b - a);
    e2_.push_back(c - a);
    order_.push_back(static_cast<int>(order_.size()));
  }
  if (!order_.empty()) build(0, static_cast<int>(order_.size()));
}

int RayCaster::build(int first, int count) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  Node node;
  node.lo = glm::dvec3(std::numeric_limits<double>::infinity());
  node.hi = -node.lo;
  glm::dvec3 clo = node.lo, chi = node.hi;  // centroid bounds, to choose the split axis
  for (int k = first; k < first + count; ++k) {
    const auto t = static_cast<std::size_t>(order_[static_cast<std::size_t>(k)]);
    for (const glm::dvec3& p : {a_[t], a_[t] + e1_[t], a_[t] + e2_[t]}) {
      node.lo = glm::min(node.lo, p);
      node.hi = glm::max(node.hi, p);
    }
    const glm::dvec3 c = a_[t] + (e1_[t] + e2_[t]) / 3.0;
    clo = glm::min(clo, c);
    chi = glm::max(chi, c);
  }
  if (count <= 4) {
    node.first = first;
    node.count = count;
  } else {
    const glm::dvec3 ext = chi - clo;
    const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
    const int mid = first + count / 2;
    auto centroid = [&](int t) {
      const auto i = static_cast<std::size_t>(t);
      return (a_[i] + (e1_[i] + e2_[i]) / 3.0)[axis];
    };
    std::nth_element(order_.begin() + first, order_.begin() + mid, order_.begin() + first + count,
                     [&](int x, int y) { return centroid(x) < centroid(y); });
    node.left = build(first, mid - first);
    node.right = build(mid, first + count - mid);
  }
  nodes_[static_cast<std::size_t>(index)] = node;
  return index;
}

std::optional<Hit> RayCaster::cast(const glm::dvec3& o, const glm::dvec3& d) const {
  Hit best;
  best.t = std::numeric_limits<double>::infinity();
  if (nodes_.empty()) return std::nullopt;
  const glm::dvec3 inv(1.0 / d.x, 1.0 / d.y, 1.0 / d.z);
  // Slab test; boxes are widened by a relative epsilon so hits on a face that lies in a box's
  // plane (flat walls) are never lost to rounding.
  auto enters = [&](const Node& n) {
    const glm::dvec3 pad = 1e-9 * (glm::abs(n.lo) + glm::abs(n.hi)) + 1e-9;
    const glm::dvec3 t0 = (n.lo - pad - o) * inv, t1 = (n.hi + pad - o) * inv;
    const glm::dvec3 tmin = glm::min(t0, t1), tmax = glm::max(t0, t1);
    const double enter = std::max({tmin.x, tmin.y, tmin.z, 0.0});
    const double leave = std::min({tmax.x, tmax.y, tmax.z, best.t});
    return enter <= leave;
  };
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[static_cast<std::size_t>(stack[--top])];
    if (!enters(n)) continue;
    if (n.left >= 0) {
      stack[top++] = n.left;
      stack[top++] = n.right;
      continue;
    }
    for (int k = n.first; k < n.first + n.count; ++k) {
      const auto i = static_cast<std::size_t>(order_[static_cast<std::size_t>(k)]);
      const glm::dvec3 p = glm::cross(d, e2_[i]);
      const double det = glm::dot(e1_[i], p);
      if (std::abs(det) < 1e-12) continue;
      const double inv_det = 1.0 / det;
      const glm::dvec3 s = o - a_[i];
      const double u = glm::dot(s, p) * inv_det;
      if (u < 0 || u > 1) continue;
      const glm::dvec3 q = glm::cross(s, e1_[i]);
      const double v = glm::dot(d, q) * inv_det;
      if (v < 0 || u + v > 1) continue;
      const double t = glm::dot(e2_[i], q) * inv_det;
      // Ties (a ray through a shared edge) go to the lower triangle index, as a linear scan did.
      if (t > 1e-9 && (t < best.t || (t == best.t && static_cast<int>(i) < best.triangle))) {
        best.t = t;
        best.triangle = static_cast<int>(i);
      }
    }
  }
  if (best.triangle < 0) return std::nullopt;
  best.point = o + best.t * d;
  return best;
}

bool RayCaster::visible(const glm::dvec3& from, const glm::dvec3& point) const {
  const glm::dvec3 d = point - from;
  auto h = cast(from, d);  // t in units of the whole segment
  return h && h->t > 1.0 - 1e-6;
}

glm::dvec3 rayThrough(const PinholeView& view, double u, double v) {
  const glm::dvec3 dev((u - view.cx) / view.fx, (v - view.cy) / view.fy, 1.0);
  const glm::dmat3 r(view.world_to_device);  // upper-left 3x3: world -> device rotation
  return glm::transpose(r) * dev;
}

double srgbToLinear(double c) {
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}
double linearToSrgb(double l) {
  l = std::clamp(l, 0.0, 1.0);
  return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1 / 2.4) - 0.055;
}

double sampleBilinear(const cv::Mat& image, double x, double y, int c, bool srgb) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  auto at = [&](int xx, int yy) {
    xx = std::clamp(xx, 0, image.cols - 1);
    yy = std::clamp(yy, 0, image.rows - 1);
    const double v = image.ptr<std::uint8_t>(yy)[xx * image.channels() + c] / 255.0;
    return srgb ? srgbToLinear(v) : v;
  };
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
         fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

}  // namespace procam::render::test
