#include "firmware_host/rig_calibration/unit_calibration_io.hpp"

#include <cmath>
#include <system_error>

#include <opencv2/core/persistence.hpp>

#include "vision/atomic_file.hpp"
#include "vision/storage_file.hpp"
#include "vision/storage_matrix.hpp"

namespace procam::unit {
namespace {

using Err = std::unexpected<std::string>;

void writeDevice(cv::FileStorage& fs, const DeviceCalibration& d) {
  fs << "{";
  fs << "name" << d.name;
  fs << "calibrated" << (d.calibrated ? 1 : 0);
  fs << "image_width" << d.model.size.width << "image_height" << d.model.size.height;
  if (d.calibrated) {
    fs << "camera_matrix" << cv::Mat(d.model.K);
    fs << "distortion_coefficients" << d.model.distortionMat();
    fs << "rms" << d.rms_px;
    fs << "R" << cv::Mat(d.world_to_device.R);
    fs << "T" << cv::Mat(d.world_to_device.T);
  }
  fs << "}";
}

struct Reader {
  std::string file;

  std::string field(const std::string& where, const std::string& key) const {
    return file + ": field '" + where + "." + key + "'";
  }

  std::expected<cv::Mat, std::string> matrix(const cv::FileNode& node, const std::string& where,
                                             const std::string& key, int rows, int cols,
                                             const std::string& expected) const {
    const cv::FileNode n = node[key];
    if (n.empty()) return Err(field(where, key) + ": missing, expected " + expected);
    auto m = vision::readRealMatrix(n);
    if (!m) return Err(field(where, key) + ": value " + m.error() + " (" + expected + ")");
    if (rows > 0 && (m->rows != rows || m->cols != cols))
      return Err(field(where, key) + ": value is " + std::to_string(m->rows) + "x" +
                 std::to_string(m->cols) + ", expected " + expected);
    return *m;
  }

  std::expected<int, std::string> integer(const cv::FileNode& node, const std::string& where,
                                          const std::string& key, int lo, int hi) const {
    const cv::FileNode n = node[key];
    const std::string expected =
        "a whole number from " + std::to_string(lo) + " to " + std::to_string(hi);
    if (n.empty()) return Err(field(where, key) + ": missing, expected " + expected);
    if (!n.isInt() && !n.isReal())
      return Err(field(where, key) + ": value '" + (n.isString() ? n.string() : "?") +
                 "' is not a number, expected " + expected);
    const double v = n.real();
    if (!(v >= lo && v <= hi && v == std::floor(v)))
      return Err(field(where, key) + ": value " + std::to_string(v) + ", expected " + expected);
    return static_cast<int>(v);
  }

  std::expected<DeviceCalibration, std::string> device(const cv::FileNode& n,
                                                       const std::string& where) const {
    DeviceCalibration d;
    if (!n.isMap()) return Err(file + ": field '" + where + "': expected a map of device fields");
    if (!n["name"].isString() || n["name"].string().empty())
      return Err(field(where, "name") + ": missing or not text, expected the device's name");
    d.name = n["name"].string();
    auto cal = integer(n, where, "calibrated", 0, 1);
    if (!cal) return Err(cal.error());
    d.calibrated = *cal == 1;
    auto w = integer(n, where, "image_width", 1, 100000);
    if (!w) return Err(w.error());
    auto h = integer(n, where, "image_height", 1, 100000);
    if (!h) return Err(h.error());
    d.model.size = {*w, *h};
    if (!d.calibrated) return d;

    auto K = matrix(n, where, "camera_matrix", 3, 3, "a 3x3 camera matrix");
    if (!K) return Err(K.error());
    d.model.K = cv::Matx33d(K->ptr<double>());
    auto D = matrix(n, where, "distortion_coefficients", -1, -1, "1x4, 1x5 or 1x8 coefficients");
    if (!D) return Err(D.error());
    if (auto r = d.model.setDistortion(*D); !r)
      return Err(field(where, "distortion_coefficients") + ": " + r.error());
    if (auto r = d.model.validate(where); !r) return Err(file + ": " + r.error());
    const cv::FileNode rms = n["rms"];
    if (rms.empty() || !(rms.isReal() || rms.isInt()) || !(rms.real() >= 0))
      return Err(field(where, "rms") + ": missing or not a number >= 0, expected the RMS in px");
    d.rms_px = rms.real();
    auto R = matrix(n, where, "R", 3, 3, "a 3x3 rotation (world -> device)");
    if (!R) return Err(R.error());
    auto T = matrix(n, where, "T", 3, 1, "a 3x1 translation in mm (world -> device)");
    if (!T) return Err(T.error());
    d.world_to_device.R = cv::Matx33d(R->ptr<double>());
    d.world_to_device.T = cv::Vec3d(T->ptr<double>());
    if (auto r = d.world_to_device.validate(where); !r)
      return Err(field(where, "R") + ": " + r.error());
    return d;
  }

  std::expected<std::vector<DeviceCalibration>, std::string> devices(const cv::FileStorage& fs,
                                                                     const std::string& key) const {
    const cv::FileNode n = fs[key];
    if (n.empty() || !n.isSeq())
      return Err(file + ": field '" + key + "': missing or not a list, expected a list of devices");
    std::vector<DeviceCalibration> out;
    int i = 0;
    for (auto it = n.begin(); it != n.end(); ++it, ++i) {
      auto d = device(*it, key + "[" + std::to_string(i) + "]");
      if (!d) return Err(d.error());
      out.push_back(std::move(*d));
    }
    return out;
  }
};

}  // namespace

std::expected<void, std::string> writeUnitCalibration(const std::filesystem::path& path,
                                                      const UnitCalibration& calibration,
                                                      const std::string& unit_name) {
  for (const auto* list : {&calibration.cameras, &calibration.projectors})
    for (const auto& d : *list)
      if (d.calibrated) {
        if (auto r = d.model.validate(d.name); !r) return Err(path.string() + ": " + r.error());
        if (auto r = d.world_to_device.validate(d.name); !r)
          return Err(path.string() + ": " + r.error());
      }
  return vision::writeAtomically(
      path, [&](const std::filesystem::path& tmp) -> std::expected<void, std::string> {
        try {
          cv::FileStorage fs(tmp.string(), cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
          if (!fs.isOpened()) return Err(path.string() + ": cannot be written");
          fs << "unit" << unit_name;
          fs << "cameras"
             << "[";
          for (const auto& d : calibration.cameras) writeDevice(fs, d);
          fs << "]";
          fs << "projectors"
             << "[";
          for (const auto& d : calibration.projectors) writeDevice(fs, d);
          fs << "]";
          fs.release();
        } catch (const cv::Exception&) {
          return Err(path.string() + ": cannot be written: expected a writable folder");
        }
        return {};
      });
}

std::expected<UnitCalibration, std::string> readUnitCalibration(const std::filesystem::path& path) {
  Reader r{path.string()};
  auto fs = vision::openStorageFile(path, vision::InputKind::kCalibration,
                                    "a unit calibration (OpenCV FileStorage YAML)");
  if (!fs) return Err(fs.error());
  UnitCalibration out;
  try {
    auto cams = r.devices(*fs, "cameras");
    if (!cams) return Err(cams.error());
    auto projs = r.devices(*fs, "projectors");
    if (!projs) return Err(projs.error());
    out.cameras = std::move(*cams);
    out.projectors = std::move(*projs);
  } catch (const cv::Exception&) {
    return Err(path.string() +
               ": a field OpenCV cannot convert: expected the fields of a unit "
               "calibration (docs/unit_calibration.md)");
  }
  return out;
}

}  // namespace procam::unit
