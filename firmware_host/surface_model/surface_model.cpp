#include "firmware_host/surface_model/surface_model.hpp"

#include <algorithm>
#include <mutex>
#include <optional>

#include "firmware_host/surface_model/surface_model_fuse.hpp"
#include "vision/ply_io.hpp"
#include "vision/triangulation_table.hpp"

namespace procam::unit {
namespace {

std::string pairName(const UnitCalibration& cal, int c, int p) {
  return "pair (camera " + cal.cameras[static_cast<std::size_t>(c)].name + ", projector " +
         cal.projectors[static_cast<std::size_t>(p)].name + ")";
}

std::string describe(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows) + " type " +
         std::to_string(m.type());
}

}  // namespace

struct SurfaceModel::Impl {
  struct Pair {
    bool present = false;
    // The device moved and was recalibrated without new codes of this pair: `ref` holds the old
    // pose's codes, so the pair is out of the fusion until its next set is taken whole.
    bool awaiting = false;
    CodeMaps ref;
    std::optional<vision::TriangulationTable> table;
    vision::TriangulationAxis axis = vision::TriangulationAxis::kBoth;
    cv::Mat points, gap;
  };

  UnitCalibration calib;
  SurfaceModelOptions opt;
  int cameras = 0, projectors = 0;
  std::vector<Pair> pairs;
  std::vector<cv::Mat> cam_points, world_points;
  std::vector<char> held;  // per projector: its last update was held (ModelUpdate::held_projectors)
  mutable std::mutex publish_mutex;  // guards `published` only: readers never wait for a build
  std::shared_ptr<const PublishedSurface> published;
  std::uint64_t version = 0;

  Pair& pair(int c, int p) { return pairs[static_cast<std::size_t>(c * projectors + p)]; }
  const Pair& pair(int c, int p) const {
    return pairs[static_cast<std::size_t>(c * projectors + p)];
  }

  std::expected<void, std::string> check(const CodeMaps& m) const {
    if (m.camera < 0 || m.camera >= cameras || m.projector < 0 || m.projector >= projectors)
      return std::unexpected("code maps for camera " + std::to_string(m.camera) + ", projector " +
                             std::to_string(m.projector) + ": expected camera 0.." +
                             std::to_string(cameras - 1) + " and projector 0.." +
                             std::to_string(projectors - 1));
    const std::string what = pairName(calib, m.camera, m.projector);
    if (!calib.cameras[static_cast<std::size_t>(m.camera)].calibrated ||
        !calib.projectors[static_cast<std::size_t>(m.projector)].calibrated)
      return std::unexpected(what + ": a device of the pair is not calibrated");
    const cv::Size size = calib.cameras[static_cast<std::size_t>(m.camera)].model.size;
    if (m.col.type() != CV_32FC1 || m.col.size() != size)
      return std::unexpected(what + ": col map is " + describe(m.col) + ", expected " +
                             std::to_string(size.width) + "x" + std::to_string(size.height) +
                             " CV_32F");
    if (!m.row.empty() && (m.row.type() != CV_32FC1 || m.row.size() != size))
      return std::unexpected(what + ": row map is " + describe(m.row) + ", expected empty or " +
                             std::to_string(size.width) + "x" + std::to_string(size.height) +
                             " CV_32F");
    return {};
  }

  // Table (re)built from the current calibration, maps taken over, full triangulation.
  std::expected<void, std::string> setPair(const CodeMaps& m) {
    Pair& pr = pair(m.camera, m.projector);
    const std::string what = pairName(calib, m.camera, m.projector);
    if (!pr.table) {
      auto table = vision::TriangulationTable::build(calib.rig(m.camera, m.projector));
      if (!table) return std::unexpected(what + ": " + table.error());
      pr.table = std::move(*table);
    }
    pr.present = true;
    pr.awaiting = false;
    pr.ref = {m.camera, m.projector, m.col.clone(), m.row.empty() ? cv::Mat() : m.row.clone()};
    pr.axis =
        m.row.empty() ? vision::TriangulationAxis::kColumns : vision::TriangulationAxis::kBoth;
    pr.gap.release();
    auto done =
        pr.table->triangulate(pr.ref.col, pr.ref.row, pr.axis, pr.points,
                              pr.axis == vision::TriangulationAxis::kBoth ? &pr.gap : nullptr);
    if (!done) return std::unexpected(what + ": " + done.error());
    return {};
  }

  std::vector<detail::PairPoints> pairPoints(int c) const {
    std::vector<detail::PairPoints> out;
    for (int p = 0; p < projectors; ++p) {
      const Pair& pr = pair(c, p);
      if (!pr.present || pr.awaiting) continue;
      const auto& proj = calib.projectors[static_cast<std::size_t>(p)];
      // The projector's centre in the camera frame: X_proj = R X_cam + T gives C = -R^T T.
      const vision::Pose cam_to_proj = calib.rig(c, p).cam_to_proj;
      const cv::Vec3d centre = -(cam_to_proj.R.t() * cam_to_proj.T);
      out.push_back({&pr.points, &pr.gap, centre, 0.5 * (proj.model.fx() + proj.model.fy())});
    }
    return out;
  }

  void fuse(int c, std::span<const std::int32_t> pixels) {
    const auto& dev = calib.cameras[static_cast<std::size_t>(c)];
    auto& cp = cam_points[static_cast<std::size_t>(c)];
    auto& wp = world_points[static_cast<std::size_t>(c)];
    const auto pp = pairPoints(c);
    if (pp.empty()) {
      cp.release();
      wp.release();
      return;
    }
    const cv::Size size = dev.model.size;
    if (cp.empty()) {
      cp.create(size, CV_32FC3);
      wp.create(size, CV_32FC3);
      pixels = {};  // a new map is computed whole
    }
    detail::fusePixels(pp, dev.world_to_device.inverse(), pixels,
                       {.max_gap_mm = opt.max_ray_gap_mm,
                        .tolerance_mm = opt.fuse_tolerance_mm,
                        .code_sigma_px = opt.code_sigma_px,
                        .agree_sigmas = opt.agree_sigmas},
                       cp, wp);
  }

  std::expected<std::uint64_t, std::string> publish() {
    auto next = std::make_shared<PublishedSurface>();
    auto mesh = detail::meshCameras(calib, world_points, cam_points, opt.overlap_tolerance_mm,
                                    opt.simplify, next->per_camera);
    if (!mesh) return std::unexpected(mesh.error());
    next->triangles = std::move(*mesh);
    next->mesh = toRenderMesh(next->triangles);
    next->version = version + 1;
    std::lock_guard lock(publish_mutex);
    version = next->version;
    published = std::move(next);
    return version;
  }

  std::expected<void, std::string> setDevicePose(bool is_projector, int index,
                                                 const vision::Pose& pose,
                                                 std::span<const CodeMaps> maps) {
    auto& devices = is_projector ? calib.projectors : calib.cameras;
    const int count = is_projector ? projectors : cameras;
    const std::string kind = is_projector ? "projector" : "camera";
    if (index < 0 || index >= count)
      return std::unexpected(kind + " " + std::to_string(index) + ": expected 0.." +
                             std::to_string(count - 1));
    if (auto ok =
            pose.validate(kind + " " + devices[static_cast<std::size_t>(index)].name + " pose");
        !ok)
      return std::unexpected(ok.error());
    for (const CodeMaps& m : maps) {
      if (auto ok = check(m); !ok) return ok;
      if ((is_projector ? m.projector : m.camera) != index)
        return std::unexpected(pairName(calib, m.camera, m.projector) + ": maps for " + kind + " " +
                               std::to_string(index) + " expected");
    }
    devices[static_cast<std::size_t>(index)].world_to_device = pose;
    // Every table of the device depends on its pose, whether or not new maps came with it.
    for (int c = 0; c < cameras; ++c)
      for (int p = 0; p < projectors; ++p)
        if ((is_projector ? p : c) == index) pair(c, p).table.reset();
    for (int c = 0; c < cameras; ++c)
      for (int p = 0; p < projectors; ++p) {
        if ((is_projector ? p : c) != index || !pair(c, p).present) continue;
        const CodeMaps* given = nullptr;
        for (const CodeMaps& m : maps)
          if (m.camera == c && m.projector == p) given = &m;
        if (!given) {
          // Its codes are the old pose's: re-triangulated with the new one they would put the
          // surface where it is not. Out of the model until its next set (update()).
          pair(c, p).awaiting = true;
          continue;
        }
        if (auto ok = setPair(*given); !ok) return ok;
      }
    for (const CodeMaps& m : maps)
      if (!pair(m.camera, m.projector).present)
        if (auto ok = setPair(m); !ok) return ok;
    for (int c = 0; c < cameras; ++c) {
      if (!is_projector && c != index) continue;
      cam_points[static_cast<std::size_t>(c)].release();
      fuse(c, {});
    }
    if (auto v = publish(); !v) return std::unexpected(v.error());
    return {};
  }
};

SurfaceModel::SurfaceModel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SurfaceModel::SurfaceModel(SurfaceModel&&) noexcept = default;
SurfaceModel& SurfaceModel::operator=(SurfaceModel&&) noexcept = default;
SurfaceModel::~SurfaceModel() = default;

std::expected<SurfaceModel, std::string> SurfaceModel::create(const UnitCalibration& calibration,
                                                              const SurfaceModelOptions& options) {
  if (calibration.cameras.empty() || calibration.projectors.empty())
    return std::unexpected("surface model: the calibration has " +
                           std::to_string(calibration.cameras.size()) + " cameras and " +
                           std::to_string(calibration.projectors.size()) +
                           " projectors, expected at least one of each");
  if (!(options.max_ray_gap_mm > 0) || !(options.fuse_tolerance_mm > 0) ||
      !(options.overlap_tolerance_mm > 0))
    return std::unexpected(
        "surface model options: max_ray_gap_mm, fuse_tolerance_mm and overlap_tolerance_mm must "
        "be positive");
  if (!(options.code_sigma_px > 0) || !(options.agree_sigmas > 0))
    return std::unexpected("surface model options: code_sigma_px " +
                           std::to_string(options.code_sigma_px) + ", agree_sigmas " +
                           std::to_string(options.agree_sigmas) + ": expected positive values");
  for (const auto& c : calibration.cameras)
    if (c.model.size.area() <= 0)
      return std::unexpected("surface model: camera " + c.name +
                             " has no image size, expected the calibrated size");
  auto impl = std::make_unique<Impl>();
  impl->calib = calibration;
  impl->opt = options;
  impl->cameras = static_cast<int>(calibration.cameras.size());
  impl->projectors = static_cast<int>(calibration.projectors.size());
  impl->pairs.resize(static_cast<std::size_t>(impl->cameras * impl->projectors));
  impl->cam_points.resize(static_cast<std::size_t>(impl->cameras));
  impl->world_points.resize(static_cast<std::size_t>(impl->cameras));
  impl->held.assign(static_cast<std::size_t>(impl->projectors), 0);
  return SurfaceModel(std::move(impl));
}

std::expected<void, std::string> SurfaceModel::build(std::span<const CodeMaps> maps) {
  Impl& m = *impl_;
  if (maps.empty()) return std::unexpected("surface model build: no code maps given");
  std::vector<char> seen(m.pairs.size(), 0);
  for (const CodeMaps& cm : maps) {
    if (auto ok = m.check(cm); !ok) return ok;
    char& s = seen[static_cast<std::size_t>(cm.camera * m.projectors + cm.projector)];
    if (s) return std::unexpected(pairName(m.calib, cm.camera, cm.projector) + ": given twice");
    s = 1;
  }
  for (auto& pr : m.pairs) pr.present = false;
  std::fill(m.held.begin(), m.held.end(), 0);
  for (const CodeMaps& cm : maps)
    if (auto ok = m.setPair(cm); !ok) return ok;
  for (int c = 0; c < m.cameras; ++c) {
    m.cam_points[static_cast<std::size_t>(c)].release();
    m.fuse(c, {});
  }
  if (auto v = m.publish(); !v) return std::unexpected(v.error());
  return {};
}

std::expected<ModelUpdate, std::string> SurfaceModel::update(std::span<const CodeMaps> maps) {
  Impl& m = *impl_;
  for (const CodeMaps& cm : maps) {
    if (auto ok = m.check(cm); !ok) return std::unexpected(ok.error());
    if (!m.pair(cm.camera, cm.projector).present)
      return std::unexpected(pairName(m.calib, cm.camera, cm.projector) +
                             ": not in the model, expected build() to have had its maps");
    if (cm.row.empty() != m.pair(cm.camera, cm.projector).ref.row.empty())
      return std::unexpected(pairName(m.calib, cm.camera, cm.projector) +
                             ": row map present in only one of model and update");
  }
  ModelUpdate out;
  out.updated_pixels.assign(static_cast<std::size_t>(m.cameras), 0);
  out.updated_box.assign(static_cast<std::size_t>(m.cameras), {});
  for (const CodeMaps& cm : maps) {
    const auto& pr = m.pair(cm.camera, cm.projector);
    if (pr.awaiting) {
      PairChange renewed{cm.camera, cm.projector, vision::ChangeReport{}};
      renewed.renewed = true;
      out.pairs.push_back(std::move(renewed));
      continue;
    }
    // A pair with no pixel valid in both sets (a projector the camera barely sees, or one gone
    // dark) has nothing to compare: its reference stays, and a full scan redoes it.
    if (pr.ref.col.size() == cm.col.size() &&
        cv::countNonZero((pr.ref.col == pr.ref.col) & (cm.col == cm.col)) == 0) {
      out.pairs.push_back({cm.camera, cm.projector, vision::ChangeReport{}});  // kNone
      continue;
    }
    auto report = vision::detectCodeChange(pr.ref.col, pr.ref.row, cm.col, cm.row, m.opt.change);
    if (!report)
      return std::unexpected(pairName(m.calib, cm.camera, cm.projector) + ": " + report.error());
    out.pairs.push_back({cm.camera, cm.projector, std::move(*report)});
  }

  // Who moved. Codes of a turned projector change by one homography of projector coordinates
  // (change detection's drift); a turned camera's do not (its pixels slide over surfaces at
  // different depths), but nearly all of its pixels change. So: a camera moved when every one
  // of its pairs drifted or changed over more than half the pixels compared, while for each of
  // those projectors another camera saw nothing move (so the projector stayed); a projector
  // moved when every one of its pairs drifted and not all through moved cameras.
  auto drifted = [](const PairChange& pc) {
    return pc.report.kind == vision::ChangeKind::kDrift ||
           pc.report.kind == vision::ChangeKind::kDriftAndChange;
  };
  auto moved = [&](const PairChange& pc) {
    return drifted(pc) ||
           (pc.report.compared > 0 && 2 * pc.report.pixels.size() > pc.report.compared);
  };
  for (int c = 0; c < m.cameras; ++c) {
    int n = 0, all_moved = 1, witnessed = 1;
    for (const auto& pc : out.pairs) {
      if (pc.camera != c || pc.renewed) continue;
      ++n;
      all_moved &= moved(pc);
      bool still = false;
      for (const auto& other : out.pairs)
        if (other.projector == pc.projector && other.camera != c && !other.renewed && !moved(other))
          still = true;
      witnessed &= still;
    }
    if (n >= 1 && all_moved && witnessed) out.drifted_cameras.push_back(c);
  }
  auto cameraMoved = [&](int c) {
    return std::find(out.drifted_cameras.begin(), out.drifted_cameras.end(), c) !=
           out.drifted_cameras.end();
  };
  for (int p = 0; p < m.projectors; ++p) {
    int n = 0, d = 0, big = 0, by_camera = 0;
    for (const auto& pc : out.pairs)
      if (pc.projector == p && !pc.renewed)
        ++n, d += drifted(pc), big += moved(pc), by_camera += cameraMoved(pc.camera);
    if (n == 0) continue;
    if (d == n && by_camera < n) {
      out.drifted_projectors.push_back(p);
    } else if (big == n && by_camera == 0 && !m.held[static_cast<std::size_t>(p)]) {
      // Every pair disagrees over most of its view, and not as one drift: the projector may
      // have turned while this set was shown. Hold its codes until the next set decides.
      out.held_projectors.push_back(p);
    }
    m.held[static_cast<std::size_t>(p)] =
        std::find(out.held_projectors.begin(), out.held_projectors.end(), p) !=
        out.held_projectors.end();
  }
  auto projectorMoved = [&](int p) {
    return std::find(out.drifted_projectors.begin(), out.drifted_projectors.end(), p) !=
           out.drifted_projectors.end();
  };
  auto projectorHeld = [&](int p) {
    return std::find(out.held_projectors.begin(), out.held_projectors.end(), p) !=
           out.held_projectors.end();
  };

  // Pairs awaiting their codes since their device was recalibrated: taken whole.
  std::vector<char> refuse(static_cast<std::size_t>(m.cameras), 0);
  for (std::size_t k = 0; k < out.pairs.size(); ++k) {
    if (!out.pairs[k].renewed) continue;
    if (auto ok = m.setPair(maps[k]); !ok) return std::unexpected(ok.error());
    refuse[static_cast<std::size_t>(maps[k].camera)] = 1;
  }

  // Surface changes: take over the new codes at the changed pixels, re-triangulate those only.
  std::vector<std::vector<char>> touched(static_cast<std::size_t>(m.cameras));
  for (std::size_t k = 0; k < out.pairs.size(); ++k) {
    const PairChange& pc = out.pairs[k];
    // A moved device's codes say nothing about the office until it is recalibrated.
    if (pc.renewed || pc.report.kind != vision::ChangeKind::kSurfaceChanged ||
        cameraMoved(pc.camera) || projectorMoved(pc.projector) || projectorHeld(pc.projector))
      continue;
    const CodeMaps& cm = maps[k];
    auto& pr = m.pair(pc.camera, pc.projector);
    float* rc = pr.ref.col.ptr<float>(0);
    float* rr = pr.ref.row.empty() ? nullptr : pr.ref.row.ptr<float>(0);
    const float* nc = cm.col.ptr<float>(0);
    const float* nr = cm.row.empty() ? nullptr : cm.row.ptr<float>(0);
    for (std::int32_t i : pc.report.pixels) {
      rc[i] = nc[i];
      if (rr) rr[i] = nr[i];
    }
    auto ok = pr.table->update(pr.ref.col, pr.ref.row, pc.report.pixels, pr.axis, pr.points,
                               pr.gap.empty() ? nullptr : &pr.gap);
    if (!ok) return std::unexpected(pairName(m.calib, pc.camera, pc.projector) + ": " + ok.error());
    auto& t = touched[static_cast<std::size_t>(pc.camera)];
    if (t.empty()) t.assign(pr.ref.col.total(), 0);
    for (std::int32_t i : pc.report.pixels) t[static_cast<std::size_t>(i)] = 1;
  }
  bool any = false;
  for (int c = 0; c < m.cameras; ++c) {
    if (refuse[static_cast<std::size_t>(c)]) {
      // A renewed pair changes the camera's fusion wherever it has codes: fused whole.
      const cv::Size size = m.calib.cameras[static_cast<std::size_t>(c)].model.size;
      m.cam_points[static_cast<std::size_t>(c)].release();
      m.fuse(c, {});
      out.updated_pixels[static_cast<std::size_t>(c)] = static_cast<std::size_t>(size.area());
      out.updated_box[static_cast<std::size_t>(c)] = cv::Rect({0, 0}, size);
      any = true;
      continue;
    }
    const auto& t = touched[static_cast<std::size_t>(c)];
    if (t.empty()) continue;
    const int w = m.calib.cameras[static_cast<std::size_t>(c)].model.size.width;
    std::vector<std::int32_t> pixels;
    int x0 = w, y0 = 1 << 30, x1 = -1, y1 = -1;
    for (std::size_t i = 0; i < t.size(); ++i)
      if (t[i]) {
        pixels.push_back(static_cast<std::int32_t>(i));
        const int x = static_cast<int>(i) % w, y = static_cast<int>(i) / w;
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
      }
    m.fuse(c, pixels);
    out.updated_pixels[static_cast<std::size_t>(c)] = pixels.size();
    out.updated_box[static_cast<std::size_t>(c)] = cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
    any = true;
  }
  if (any) {
    auto v = m.publish();
    if (!v) return std::unexpected(v.error());
  }
  out.version = m.version;
  return out;
}

std::expected<void, std::string> SurfaceModel::setProjectorPose(int projector,
                                                                const vision::Pose& world_to_device,
                                                                std::span<const CodeMaps> maps) {
  return impl_->setDevicePose(true, projector, world_to_device, maps);
}

std::expected<void, std::string> SurfaceModel::setCameraPose(int camera,
                                                             const vision::Pose& world_to_device,
                                                             std::span<const CodeMaps> maps) {
  return impl_->setDevicePose(false, camera, world_to_device, maps);
}

std::shared_ptr<const PublishedSurface> SurfaceModel::surface() const {
  std::lock_guard lock(impl_->publish_mutex);
  return impl_->published;
}

const cv::Mat& SurfaceModel::worldPoints(int camera) const {
  return impl_->world_points.at(static_cast<std::size_t>(camera));
}
const cv::Mat& SurfaceModel::cameraPoints(int camera) const {
  return impl_->cam_points.at(static_cast<std::size_t>(camera));
}

const CodeMaps* SurfaceModel::maps(int camera, int projector) const {
  const Impl& m = *impl_;
  if (camera < 0 || camera >= m.cameras || projector < 0 || projector >= m.projectors)
    return nullptr;
  const auto& pr = m.pair(camera, projector);
  return pr.present ? &pr.ref : nullptr;
}

bool SurfaceModel::awaitingCodes(int camera, int projector) const {
  const Impl& m = *impl_;
  if (camera < 0 || camera >= m.cameras || projector < 0 || projector >= m.projectors) return false;
  const auto& pr = m.pair(camera, projector);
  return pr.present && pr.awaiting;
}

const UnitCalibration& SurfaceModel::calibration() const {
  return impl_->calib;
}
const SurfaceModelOptions& SurfaceModel::options() const {
  return impl_->opt;
}

std::expected<void, std::string> SurfaceModel::writePly(const std::filesystem::path& path) const {
  const auto s = surface();
  if (!s) return std::unexpected(path.string() + ": no surface published yet (build() first)");
  return vision::writeMeshPly(path, s->triangles);
}

render::Mesh toRenderMesh(const vision::TriangleMesh& world_mesh) {
  render::Mesh out;
  out.positions.reserve(world_mesh.vertices.size());
  for (const cv::Vec3f& v : world_mesh.vertices) out.positions.emplace_back(v[0], v[1], v[2]);
  out.indices.reserve(world_mesh.faces.size() * 3);
  for (const cv::Vec3i& f : world_mesh.faces)
    for (int k = 0; k < 3; ++k) out.indices.push_back(static_cast<std::uint32_t>(f[k]));
  render::computeNormals(out);
  return out;
}

}  // namespace procam::unit
