#include "tests/vision/model_scene.hpp"

#include <cmath>
#include <limits>
#include <random>

#include "vision/icp.hpp"

namespace procam::test {

std::optional<double> Scene::intersect(const cv::Vec3d& o, const cv::Vec3d& d, int* label) const {
  double best = std::numeric_limits<double>::infinity();
  int what = -1;
  for (std::size_t i = 0; i < rects.size(); ++i) {
    const Rect& r = rects[i];
    const cv::Vec3d n = r.u.cross(r.v);
    const double den = n.dot(d);
    if (std::abs(den) < 1e-12) continue;
    const double t = n.dot(r.centre - o) / den;
    if (t <= 1e-6 || t >= best) continue;
    const cv::Vec3d q = o + t * d - r.centre;
    if (std::abs(q.dot(r.u)) <= r.half_u && std::abs(q.dot(r.v)) <= r.half_v) {
      best = t;
      what = int(i);
    }
  }
  for (std::size_t i = 0; i < spheres.size(); ++i) {
    const Sphere& s = spheres[i];
    const cv::Vec3d oc = o - s.centre;
    const double b = oc.dot(d), c = oc.dot(oc) - s.radius * s.radius;
    const double disc = b * b - c;
    if (disc < 0) continue;
    const double t = -b - std::sqrt(disc);
    if (t > 1e-6 && t < best) {
      best = t;
      what = 1000 + int(i);
    }
  }
  if (label) *label = what;
  if (!std::isfinite(best)) return std::nullopt;
  return best;
}

void Scene::addBox(const cv::Vec3d& c, const cv::Vec3d& h) {
  const cv::Vec3d X(1, 0, 0), Y(0, 1, 0), Z(0, 0, 1);
  rects.push_back({c + cv::Vec3d(h[0], 0, 0), Y, Z, h[1], h[2]});
  rects.push_back({c - cv::Vec3d(h[0], 0, 0), Y, Z, h[1], h[2]});
  rects.push_back({c + cv::Vec3d(0, h[1], 0), X, Z, h[0], h[2]});
  rects.push_back({c - cv::Vec3d(0, h[1], 0), X, Z, h[0], h[2]});
  rects.push_back({c + cv::Vec3d(0, 0, h[2]), X, Y, h[0], h[1]});
  rects.push_back({c - cv::Vec3d(0, 0, h[2]), X, Y, h[0], h[1]});
}

Scene wallScene() {
  Scene s;
  s.rects.push_back({{0, 0, 2500}, {1, 0, 0}, {0, 1, 0}, 3000, 3000});
  return s;
}

Scene officeScene(bool with_board, double shift) {
  Scene s = wallScene();
  // Desk top, 1.2 m deep against the wall.
  s.rects.push_back({{0, 600, 1900}, {1, 0, 0}, {0, 0, 1}, 1500, 600});
  if (with_board) {
    // The seed's board: 600 x 450 mm, 20 mm thick, foot on the desk, top against the wall.
    const double lean = 15.0 * CV_PI / 180.0;
    const cv::Vec3d up(0, -std::cos(lean), std::sin(lean));  // towards the wall as it rises
    const cv::Vec3d across(1, 0, 0);
    const cv::Vec3d normal = across.cross(up);  // faces the camera (-z)
    const double half_h = 225, half_w = 300, half_t = 10;
    const cv::Vec3d foot(-300 + shift, 600, 2500 - 2 * half_h * std::sin(lean) - 2 * half_t);
    const cv::Vec3d centre = foot + half_h * up + half_t * normal * -1.0;
    s.rects.push_back({centre + half_t * normal, across, up, half_w, half_h});  // front
    s.rects.push_back({centre + half_w * across, up, normal, half_h, half_t});  // sides
    s.rects.push_back({centre - half_w * across, up, normal, half_h, half_t});
    s.rects.push_back({centre + half_h * up, across, normal, half_w, half_t});  // top edge
  }
  s.addBox({450, 500, 2000}, {120, 100, 150});
  s.spheres.push_back({{150, 480, 1700}, 120});
  return s;
}

vision::CameraModel testCamera(int width, int height, double f) {
  vision::CameraModel c;
  c.K = cv::Matx33d(f, 0, (width - 1) / 2.0, 0, f, (height - 1) / 2.0, 0, 0, 1);
  c.size = {width, height};
  return c;
}

vision::Pose lookAt(const cv::Vec3d& eye, const cv::Vec3d& target) {
  const cv::Vec3d z = cv::normalize(target - eye);
  cv::Vec3d x = cv::normalize(cv::Vec3d(0, 1, 0).cross(z));
  const cv::Vec3d y = z.cross(x);
  vision::Pose p;  // world -> camera: rows are the camera axes in the world
  p.R = cv::Matx33d(x[0], x[1], x[2], y[0], y[1], y[2], z[0], z[1], z[2]);
  p.T = -(p.R * eye);
  return p;
}

namespace {

// Camera pixel -> world hit point, or nullopt.
std::optional<cv::Vec3d> hit(const Scene& scene, const vision::CameraModel& cam,
                             const vision::Pose& w2c, int x, int y, int* label = nullptr) {
  const vision::Pose c2w = w2c.inverse();
  const cv::Vec3d dir_cam = cv::normalize(cam.ray({double(x), double(y)}));
  const cv::Vec3d o = c2w.T, d = c2w.R * dir_cam;
  auto t = scene.intersect(o, d, label);
  if (!t) return std::nullopt;
  return o + *t * d;
}

}  // namespace

cv::Mat renderPointMap(const Scene& scene, const vision::CameraModel& cam, const vision::Pose& w2c,
                       double sigma, std::uint64_t seed, cv::Mat* labels) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::Mat out(cam.size, CV_32FC3, cv::Scalar::all(nan));
  if (labels) labels->create(cam.size, CV_32S);
  for (int y = 0; y < cam.size.height; ++y)
    for (int x = 0; x < cam.size.width; ++x) {
      int label = -1;
      auto X = hit(scene, cam, w2c, x, y, &label);
      if (labels) labels->at<int>(y, x) = label;
      if (!X) continue;
      cv::Vec3d Xc = w2c.apply(*X);
      if (sigma > 0) Xc += cv::normalize(Xc) * (sigma * noise(rng));
      out.at<cv::Vec3f>(y, x) = cv::Vec3f(Xc);
    }
  return out;
}

CodeView renderCodes(const Scene& scene, const vision::CameraModel& cam, const vision::Pose& w2c,
                     const vision::CameraModel& proj, const vision::Pose& w2p, double sigma,
                     double code_sigma, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  CodeView v;
  v.col = cv::Mat(cam.size, CV_32F, cv::Scalar(nan));
  v.row = cv::Mat(cam.size, CV_32F, cv::Scalar(nan));
  v.points = cv::Mat(cam.size, CV_32FC3, cv::Scalar::all(nan));
  const vision::Pose p2w = w2p.inverse();
  for (int y = 0; y < cam.size.height; ++y)
    for (int x = 0; x < cam.size.width; ++x) {
      auto X = hit(scene, cam, w2c, x, y);
      if (!X) continue;
      const cv::Vec3d Xp = w2p.apply(*X);
      const cv::Point2d px = proj.project(Xp);
      if (!(px.x >= 0 && px.y >= 0 && px.x <= proj.size.width - 1 && px.y <= proj.size.height - 1))
        continue;
      // Lit only if the projector's own ray reaches this point first (no shadow).
      const cv::Vec3d d = p2w.R * cv::normalize(Xp);
      auto t = scene.intersect(p2w.T, d);
      if (!t || std::abs(*t - cv::norm(Xp)) > 0.5) continue;
      cv::Vec3d Xc = w2c.apply(*X);
      if (sigma > 0) Xc += cv::normalize(Xc) * (sigma * noise(rng));
      v.points.at<cv::Vec3f>(y, x) = cv::Vec3f(Xc);
      v.col.at<float>(y, x) = float(px.x + code_sigma * noise(rng));
      v.row.at<float>(y, x) = float(px.y + code_sigma * noise(rng));
    }
  return v;
}

}  // namespace procam::test

namespace procam::test {
cv::Mat renderTextureImage(const Scene& scene, const vision::CameraModel& cam,
                           const vision::Pose& w2c, const vision::CameraModel& proj,
                           const vision::Pose& w2p, const cv::Mat& texture, double albedo,
                           double ambient, double noise, std::uint64_t seed) {
  const CodeView v = renderCodes(scene, cam, w2c, proj, w2p, 0, 0, seed);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  cv::Mat img(cam.size, CV_8U);
  for (int y = 0; y < cam.size.height; ++y)
    for (int x = 0; x < cam.size.width; ++x) {
      double value = ambient;
      const float c = v.col.at<float>(y, x), r = v.row.at<float>(y, x);
      if (std::isfinite(c) && std::isfinite(r))
        value += albedo * texture.at<uchar>(int(std::lround(r)), int(std::lround(c)));
      img.at<uchar>(y, x) = cv::saturate_cast<uchar>(value + noise * n(rng));
    }
  return img;
}

const cv::Mat& figureWallMap() {
  static const cv::Mat wall = renderPointMap(wallScene(), testCamera(640, 480, 520),
                                             lookAt({-800, 0, 0}, {0, 0, 2500}), 0.1, 11);
  return wall;
}

const cv::Mat& figureOfficeMap() {
  static const cv::Mat office = renderPointMap(officeScene(), testCamera(640, 480, 520),
                                               lookAt({0, -300, 0}, {0, 250, 2200}), 0.1, 7);
  return office;
}

const FigureRegistrationCase& figureRegistrationCase() {
  static const FigureRegistrationCase c = [] {
    FigureRegistrationCase x;
    const auto cam = testCamera(320, 240, 400);
    const vision::Pose w2a = lookAt({-350, -300, 0}, {-600, 250, 2300});
    const vision::Pose w2b = lookAt({350, -280, 40}, {600, 250, 2300});
    x.a = vision::cloudFromPointMap(renderPointMap(officeScene(), cam, w2a, 0.2, 1));
    x.b = vision::cloudFromPointMap(renderPointMap(officeScene(), cam, w2b, 0.2, 2));
    vision::estimateNormals(x.b);
    x.truth = w2a.inverse().then(w2b);
    x.start = x.truth.then(
        vision::Pose::fromRodrigues(cv::normalize(cv::Vec3d(0.3, -0.8, 0.5)) * (2.0 * CV_PI / 180),
                                    cv::normalize(cv::Vec3d(1, 0.5, -0.7)) * 20.0));
    return x;
  }();
  return c;
}
}  // namespace procam::test
