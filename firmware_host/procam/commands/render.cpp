// procam render: one frame of the display side (render/) from calibration files, the surface mesh,
// a viewer's eye and a scene: each projector's drive image, its packed 24-bit frame and its 16-bit
// blend mask, written into a directory.
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/cli/command_registry.hpp"
#include "render/egl_context.hpp"
#include "render/mesh_io.hpp"
#include "render/renderer.hpp"
#include "sched/plan_builder.hpp"
#include "vision/calib_io.hpp"
#include "vision/model_io.hpp"

namespace {

namespace pr = procam::render;
namespace fs = std::filesystem;

// "X,Y,Z" -> three finite numbers.
bool parseVec3(const std::string& s, glm::dvec3& out) {
  double v[3];
  std::size_t pos = 0;
  for (int k = 0; k < 3; ++k) {
    const std::size_t end = k < 2 ? s.find(',', pos) : s.size();
    if (end == std::string::npos) return false;
    const std::string part = s.substr(pos, end - pos);
    char* stop = nullptr;
    v[k] = std::strtod(part.c_str(), &stop);
    if (part.empty() || stop != part.c_str() + part.size() || !std::isfinite(v[k])) return false;
    pos = end + 1;
  }
  out = {v[0], v[1], v[2]};
  return true;
}

bool parseSize(const std::string& s, cv::Size& out) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || x != 'x' || w < 16 || h < 16 ||
      w > 8192 || h > 8192)
    return false;
  out = {w, h};
  return true;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

int runRender(int argc, char** argv) {
  procam::cli::ArgParser args(
      argv[0],
      "Renders one frame for a tracked viewer: pass 1 (the scene from the eye), pass 2 per\n"
      "projector (the surface mesh from the projector, textured from the eye), blend masks, and\n"
      "the packing into 24 bit planes. World frame = the frame of the calibration files' camera\n"
      "(the one the surface mesh is in; several files must share it), millimetres.\n"
      "Writes into DIR, per projector i: projector<i>_frame.png (drive levels, 8-bit BGR),\n"
      "projector<i>_packed.png (the 24-bit frame, R G B bytes as the DMD controller reads them),\n"
      "projector<i>_blend.png (16-bit alpha, 65535 = full light, device pixels).");
  args.option("--calib", "FILE",
              "projector-camera calibration (procam calibrate YAML or another known layout); more "
              "may follow as arguments, one per projector",
              true);
  args.option("--mesh", "FILE", "display surface (.ply or .obj)", true);
  args.option("--eye", "X,Y,Z", "viewer's eye position (mm, world frame)", true);
  args.option("--scene", "FILE",
              "a 3D scene (.obj, .ply, .gltf, .glb) or an image (.png, .jpg) on a plane", true);
  args.option("--scene-scale", "S",
              "world units (mm) per unit of a 3D scene's file, e.g. 1000 for glTF's metres", false,
              "1");
  args.option("--out", "DIR", "output directory (created if missing)", true);
  args.option("--eye-size", "WxH", "desired image size", false, "1024x768");
  args.option("--fov", "DEGREES", "the eye's horizontal field of view", false, "60");
  args.option("--ramp", "PIXELS", "blend ramp width in projector pixels", false, "64");
  args.positional("FILE", "further calibration files");
  if (auto rc = args.parse(argc, argv)) return *rc;
  const std::string prog = args.program();
  auto bad = [&](const std::string& message) {
    std::fprintf(stderr, "%s: %s\n", prog.c_str(), message.c_str());
    return procam::cli::kExitBadInput;
  };

  // Every input is read and checked before the GPU starts or anything is written.
  glm::dvec3 eye;
  if (!parseVec3(*args.get("--eye"), eye))
    return bad("--eye: '" + *args.get("--eye") + "', expected X,Y,Z (three numbers in mm)");
  cv::Size eye_size;
  if (!parseSize(*args.get("--eye-size"), eye_size))
    return bad("--eye-size: '" + *args.get("--eye-size") +
               "', expected WxH with 16 to 8192 pixels each, e.g. 1024x768");
  char* stop = nullptr;
  const std::string fov_text = *args.get("--fov");
  const double fov = std::strtod(fov_text.c_str(), &stop);
  if (stop == fov_text.c_str() || *stop != 0 || !(fov > 1 && fov < 170))
    return bad("--fov: '" + fov_text + "', expected degrees between 1 and 170");
  const std::string ramp_text = *args.get("--ramp");
  const double ramp = std::strtod(ramp_text.c_str(), &stop);
  if (stop == ramp_text.c_str() || *stop != 0 || !(ramp >= 1 && ramp <= 1024))
    return bad("--ramp: '" + ramp_text + "', expected pixels between 1 and 1024");

  const std::string scale_text = *args.get("--scene-scale");
  const double scene_scale = std::strtod(scale_text.c_str(), &stop);
  if (stop == scale_text.c_str() || *stop != 0 || !(scene_scale > 0 && std::isfinite(scene_scale)))
    return bad("--scene-scale: '" + scale_text + "', expected a positive number");

  std::vector<std::string> calib_files{*args.get("--calib")};
  for (const auto& p : args.positionals()) calib_files.push_back(p);
  std::vector<pr::ProjectorSetup> setups;
  for (const auto& f : calib_files) {
    auto rig = procam::vision::readRigCalibration(f);
    if (!rig) return bad("--calib: " + rig.error());
    pr::ProjectorSetup s;
    s.name = fs::path(f).stem().string();
    s.model = rig->projector;
    s.world_to_projector = rig->cam_to_proj;
    setups.push_back(std::move(s));
  }
  auto surface = pr::loadMesh(*args.get("--mesh"));
  if (!surface) return bad("--mesh: " + surface.error());
  if (surface->indices.empty())
    return bad("--mesh: " + *args.get("--mesh") + ": no triangles, expected a surface");

  glm::dvec3 lo(1e300), hi(-1e300);
  for (const auto& p : surface->positions) {
    lo = glm::min(lo, glm::dvec3(p));
    hi = glm::max(hi, glm::dvec3(p));
  }
  const glm::dvec3 centre = 0.5 * (lo + hi);
  if (glm::length(centre - eye) < 1e-6)
    return bad("--eye: at the surface's centre, expected a position it can be seen from");
  // The eye looks at the surface's centre, its image "down" along the world's +y: the world is
  // the calibration camera's frame (y down, as OpenCV), and the unit hangs level on the ceiling.
  const pr::PinholeView eye_view = pr::lookAtView(eye, centre, {0, 1, 0}, eye_size, fov);

  const fs::path scene_path = *args.get("--scene");
  const std::string ext = lower(scene_path.extension().string());
  pr::Mesh scene;
  if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") {
    cv::Mat image = cv::imread(scene_path.string(), cv::IMREAD_COLOR);
    if (image.empty()) return bad("--scene: " + scene_path.string() + ": not a readable image");
    scene = pr::desktopPlane(image, eye_view, glm::length(centre - eye));
  } else if (ext == ".obj" || ext == ".ply" || ext == ".gltf" || ext == ".glb") {
    auto m = pr::loadMesh(scene_path);
    if (!m) return bad("--scene: " + m.error());
    scene = std::move(*m);
    for (auto& p : scene.positions) p *= static_cast<float>(scene_scale);
  } else {
    return bad("--scene: '" + scene_path.string() + "' has extension '" + ext +
               "', expected .obj, .ply, .gltf, .glb, .png or .jpg");
  }

  procam::sched::UnitTiming unit;
  unit.projectors.resize(setups.size());
  procam::sched::PlanRequest request;
  request.display_leds = "rgb";
  auto plan = procam::sched::buildPlan(request, unit);
  if (!plan) {
    std::fprintf(stderr, "%s: slot plan: %s\n", prog.c_str(), plan.error().c_str());
    return procam::cli::kExitFailure;
  }

  auto ctx = pr::EglContext::create();
  if (!ctx) {
    std::fprintf(stderr, "%s: EGL: %s\n", prog.c_str(), ctx.error().c_str());
    return procam::cli::kExitFailure;
  }
  pr::RendererOptions options;
  options.eye_size = eye_size;
  options.blend.ramp_px = ramp;
  auto r = pr::Renderer::create(**ctx, setups, options);
  if (!r) return bad("--calib: " + r.error());
  pr::Renderer& ren = **r;
  auto step = [&](std::expected<void, std::string> ok, const char* what) {
    if (!ok) std::fprintf(stderr, "%s: %s: %s\n", prog.c_str(), what, ok.error().c_str());
    return ok.has_value();
  };
  if (!step(ren.setSurface(*surface), "surface") || !step(ren.setScene(scene), "scene") ||
      !step(ren.renderFrame(eye_view, plan->frame(0), 0), "frame"))
    return procam::cli::kExitFailure;

  const fs::path out = *args.get("--out");
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) return bad("--out: " + out.string() + ": " + ec.message());
  for (int i = 0; i < ren.projectorCount(); ++i) {
    const std::string base = "projector" + std::to_string(i);
    cv::Mat packed_rgba = ren.packedFrame(i), packed_bgr;
    cv::cvtColor(packed_rgba, packed_bgr, cv::COLOR_RGBA2BGR);
    // writeImageAtomically writes a temporary name beside the file, then renames it.
    const std::pair<std::string, cv::Mat> files[] = {{base + "_frame.png", ren.driveImage(i)},
                                                     {base + "_packed.png", packed_bgr},
                                                     {base + "_blend.png", ren.blendMask16(i)}};
    for (const auto& [name, image] : files) {
      auto w = procam::vision::writeImageAtomically(out / name, image);
      if (!w) {
        std::fprintf(stderr, "%s: %s\n", prog.c_str(), w.error().c_str());
        return procam::cli::kExitFailure;
      }
      std::printf("wrote %s\n", (out / name).string().c_str());
    }
  }
  return procam::cli::kExitOk;
}

}  // namespace

PROCAM_COMMAND("render", "render one frame per projector: drive image, packed frame, blend mask",
               runRender);
