#include "vision/calib_io.hpp"

#include <cmath>
#include <system_error>
#include "vision/atomic_file.hpp"
#include "vision/calib_format.hpp"
#include "vision/storage_file.hpp"
#include "vision/storage_matrix.hpp"

#include <opencv2/core/persistence.hpp>

namespace procam::vision {

namespace {

constexpr double kNoValue = std::numeric_limits<double>::quiet_NaN();

using Err = std::unexpected<std::string>;

struct Reader {
  const cv::FileStorage& fs;
  std::string file;
  std::string layout;

  std::string where(const cv::FileNode& parent, const std::string& key) const {
    const std::string p = parent.isNamed() ? parent.name() + "." : "";
    return detail::format("{}: field '{}{}' ({} layout)", file, p, key, layout);
  }

  std::expected<cv::Mat, std::string> matrix(const cv::FileNode& parent, const std::string& key,
                                             int rows, int cols) const {
    const cv::FileNode n = parent[key];
    if (n.empty()) return Err(where(parent, key) + " is missing");
    auto m = readRealMatrix(n);
    if (!m) return Err(where(parent, key) + " " + m.error());
    if (rows > 0 && (m->rows * m->cols != rows * cols || (rows > 1 && cols > 1 && m->rows != rows)))
      return Err(detail::format("{} is {}x{}, expected {}x{}", where(parent, key), m->rows, m->cols,
                                rows, cols));
    return *m;
  }

  std::expected<int, std::string> positiveInt(const cv::FileNode& parent,
                                              const std::string& key) const {
    const cv::FileNode n = parent[key];
    if (n.empty()) return Err(where(parent, key) + " is missing");
    if (!n.isInt() && !n.isReal()) return Err(where(parent, key) + " is not a number");
    const double v = n.real();
    if (!(v >= 1 && v <= 1e6 && v == std::floor(v)))
      return Err(detail::format("{} is {}, expected a positive whole number of pixels",
                                where(parent, key), v));
    return static_cast<int>(v);
  }

  double optionalReal(const cv::FileNode& parent, const std::string& key) const {
    const cv::FileNode n = parent[key];
    if (n.empty() || !(n.isReal() || n.isInt())) return kNoValue;
    return n.real();
  }

  std::expected<CameraModel, std::string> device(const cv::FileNode& parent,
                                                 const std::string& k_key, const std::string& d_key,
                                                 const std::string& what) const {
    CameraModel m;
    auto K = matrix(parent, k_key, 3, 3);
    if (!K) return Err(K.error());
    m.K = cv::Matx33d(K->ptr<double>());
    auto D = matrix(parent, d_key, -1, -1);
    if (!D) return Err(D.error());
    if (auto r = m.setDistortion(*D); !r) return Err(where(parent, d_key) + ": " + r.error());
    if (auto r = m.validate(what); !r) return Err(file + ": " + r.error());
    return m;
  }

  std::expected<Pose, std::string> pose(const cv::FileNode& root, const std::string& r_key,
                                        const std::string& t_key) const {
    auto R = matrix(root, r_key, 3, 3);
    if (!R) return Err(R.error());
    auto T = matrix(root, t_key, 3, 1);
    if (!T) return Err(T.error());
    Pose p;
    p.R = cv::Matx33d(R->ptr<double>());
    p.T = cv::Vec3d(T->ptr<double>());
    if (auto r = p.validate(detail::format("{}: pose '{}'/'{}'", file, r_key, t_key)); !r)
      return Err(r.error());
    return p;
  }
};

std::expected<CameraModel, std::string> readProcamDevice(const Reader& rd, const cv::FileNode& n,
                                                         const std::string& what, double* rms) {
  auto m = rd.device(n, "camera_matrix", "distortion_coefficients", what);
  if (!m) return m;
  auto w = rd.positiveInt(n, "image_width");
  if (!w) return Err(w.error());
  auto h = rd.positiveInt(n, "image_height");
  if (!h) return Err(h.error());
  m->size = {*w, *h};
  *rms = rd.optionalReal(n, "rms");
  if (std::isnan(*rms)) *rms = rd.optionalReal(n, "avg_reprojection_error");
  return m;
}

std::expected<LoadedCalibration, std::string> readOpened(const cv::FileStorage& fs,
                                                         const std::string& file) {
  const cv::FileNode root = fs.root();
  LoadedCalibration out;
  auto has = [&](const char* k) { return !root[k].empty(); };

  if (has("camera") && has("projector")) {
    out.layout = CalibrationLayout::kProcamRig;
    Reader rd{fs, file, layoutName(out.layout)};
    if (!root["camera"].isMap() || !root["projector"].isMap())
      return Err(file + ": 'camera' and 'projector' must be maps (procam-rig layout)");
    auto cam = readProcamDevice(rd, root["camera"], "camera", &out.rig.camera_rms_px);
    if (!cam) return Err(cam.error());
    auto proj = readProcamDevice(rd, root["projector"], "projector", &out.rig.projector_rms_px);
    if (!proj) return Err(proj.error());
    auto pose = rd.pose(root, "R", "T");
    if (!pose) return Err(pose.error());
    out.rig.camera = *cam;
    out.rig.projector = *proj;
    out.rig.cam_to_proj = *pose;
    out.rig.joint_rms_px = rd.optionalReal(root, "rms");
    return out;
  }
  if (has("camera_matrix")) {
    out.layout = CalibrationLayout::kOpenCvCamera;
    out.has_projector = false;
    Reader rd{fs, file, layoutName(out.layout)};
    auto cam = readProcamDevice(rd, root, "camera", &out.rig.camera_rms_px);
    if (!cam) return Err(cam.error());
    out.rig.camera = *cam;
    return out;
  }
  if (has("cam_int")) {
    out.layout = CalibrationLayout::kProcamCalibrationSample;
    Reader rd{fs, file, layoutName(out.layout)};
    auto cam = rd.device(root, "cam_int", "cam_dist", "camera");
    if (!cam) return Err(cam.error());
    auto proj = rd.device(root, "proj_int", "proj_dist", "projector");
    if (!proj) return Err(proj.error());
    auto shape = rd.matrix(root, "img_shape", 2, 1);
    if (!shape) return Err(shape.error());
    const double h = shape->at<double>(0), w = shape->at<double>(1);
    if (!(h >= 1 && w >= 1))
      return Err(detail::format("{}: field 'img_shape' is ({}, {}), expected (height, width) >= 1",
                                file, h, w));
    cam->size = {static_cast<int>(w), static_cast<int>(h)};
    auto pose = rd.pose(root, "roration", "translation");
    if (!pose) return Err(pose.error());
    out.rig.camera = *cam;
    out.rig.projector = *proj;  // size unknown: this layout does not store it
    out.rig.cam_to_proj = *pose;
    out.rig.joint_rms_px = rd.optionalReal(root, "rms");
    return out;
  }
  if (has("Kc")) {
    out.layout = CalibrationLayout::kKcKp;
    Reader rd{fs, file, layoutName(out.layout)};
    auto cam = rd.device(root, "Kc", "kc", "camera");
    if (!cam) return Err(cam.error());
    auto proj = rd.device(root, "Kp", "kp", "projector");
    if (!proj) return Err(proj.error());
    auto fw = rd.positiveInt(root, "frameWidth");
    if (!fw) return Err(fw.error());
    auto fh = rd.positiveInt(root, "frameHeight");
    if (!fh) return Err(fh.error());
    auto sx = rd.positiveInt(root, "screenResX");
    if (!sx) return Err(sx.error());
    auto sy = rd.positiveInt(root, "screenResY");
    if (!sy) return Err(sy.error());
    cam->size = {*fw, *fh};
    proj->size = {*sx, *sy};
    auto pose = rd.pose(root, "Rp", "Tp");
    if (!pose) return Err(pose.error());
    out.rig.camera = *cam;
    out.rig.projector = *proj;
    out.rig.cam_to_proj = *pose;
    out.rig.camera_rms_px = rd.optionalReal(root, "cam_error");
    out.rig.projector_rms_px = rd.optionalReal(root, "proj_error");
    out.rig.joint_rms_px = rd.optionalReal(root, "stereo_error");
    return out;
  }
  std::string keys;
  for (const auto& n : root) keys += (keys.empty() ? "" : ", ") + n.name();
  return Err(detail::format(
      "{}: unknown calibration layout (top-level keys: {}); expected one of: 'camera'+'projector' "
      "maps (procam-rig), 'camera_matrix' (opencv-camera), 'cam_int'... (procam-calibration "
      "sample), 'Kc'/'Kp'... (Kc-Kp)",
      file, keys.empty() ? "none" : keys));
}

cv::Mat toMat(const cv::Matx33d& m) {
  return cv::Mat(m, true);
}

void writeDevice(cv::FileStorage& fs, const CameraModel& m, double rms) {
  fs << "camera_matrix" << toMat(m.K);
  fs << "distortion_coefficients" << m.distortionMat();
  fs << "image_width" << m.size.width;
  fs << "image_height" << m.size.height;
  if (std::isfinite(rms)) fs << "rms" << rms;
}

template <class Fn>
std::expected<void, std::string> writeStorage(const std::filesystem::path& path, Fn&& body) {
  return writeAtomically(
      path, [&](const std::filesystem::path& tmp) -> std::expected<void, std::string> {
        try {
          cv::FileStorage fs(tmp.string(), cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
          if (!fs.isOpened())
            return Err(detail::format("{}: cannot open for writing", tmp.string()));
          body(fs);
          fs.release();
        } catch (const cv::Exception&) {
          return Err(path.string() + ": cannot be written: expected a writable folder");
        }
        return {};
      });
}

}  // namespace

const char* layoutName(CalibrationLayout layout) {
  switch (layout) {
    case CalibrationLayout::kProcamRig:
      return "procam-rig";
    case CalibrationLayout::kOpenCvCamera:
      return "opencv-camera";
    case CalibrationLayout::kProcamCalibrationSample:
      return "procam-calibration-sample";
    case CalibrationLayout::kKcKp:
      return "Kc-Kp";
  }
  return "?";
}

std::expected<LoadedCalibration, std::string> readCalibration(const std::filesystem::path& path) {
  const std::string file = path.string();
  auto fs = openStorageFile(path, InputKind::kCalibration,
                            "a calibration file (OpenCV FileStorage YAML, XML or JSON, at most " +
                                byteSize(maxBytes(InputKind::kCalibration)) + ")");
  if (!fs) return Err(fs.error());
  try {
    return readOpened(*fs, file);
  } catch (const cv::Exception&) {
    return Err(file +
               ": a field OpenCV cannot convert: expected the fields of a layout procam "
               "reads (docs/calibration.md)");
  }
}

std::expected<ProCamRig, std::string> readRigCalibration(const std::filesystem::path& path) {
  auto c = readCalibration(path);
  if (!c) return Err(c.error());
  if (!c->has_projector)
    return Err(path.string() +
               ": holds one camera only (opencv-camera layout), expected a camera and a projector");
  return c->rig;
}

std::expected<void, std::string> writeRigCalibration(const std::filesystem::path& path,
                                                     const ProCamRig& rig) {
  if (auto r = rig.validate(); !r) return Err(path.string() + ": not written: " + r.error());
  return writeStorage(path, [&](cv::FileStorage& fs) {
    fs.writeComment("procam calibration: X_proj = R * X_cam + T (millimetres); RMS in pixels");
    fs << "camera"
       << "{";
    writeDevice(fs, rig.camera, rig.camera_rms_px);
    fs << "}";
    fs << "projector"
       << "{";
    writeDevice(fs, rig.projector, rig.projector_rms_px);
    fs << "}";
    fs << "R" << toMat(rig.cam_to_proj.R);
    fs << "T" << cv::Mat(rig.cam_to_proj.T, true);
    if (std::isfinite(rig.joint_rms_px)) fs << "rms" << rig.joint_rms_px;
  });
}

std::expected<void, std::string> writeCameraCalibration(const std::filesystem::path& path,
                                                        const CameraModel& camera, double rms_px) {
  if (auto r = camera.validate("camera"); !r)
    return Err(path.string() + ": not written: " + r.error());
  return writeStorage(path, [&](cv::FileStorage& fs) { writeDevice(fs, camera, rms_px); });
}

}  // namespace procam::vision
