// procam render: one frame of the display side (render/) from calibration files, the surface mesh,
// a viewer's eye and a scene: each projector's drive image, its packed 24-bit frame and its 16-bit
// blend mask, written into a directory.
#include <array>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/cli/command_registry.hpp"
#include "firmware_host/cli/numbers.hpp"
#include "firmware_host/cli/output_paths.hpp"
#include "firmware_host/cli/pixel_size.hpp"
#include "firmware_host/cli/print_error.hpp"
#include "render/egl_context.hpp"
#include "render/mesh_io.hpp"
#include "render/renderer.hpp"
#include "sched/plan_builder.hpp"
#include "vision/calib_io.hpp"
#include "vision/image_file.hpp"
#include "vision/model_io.hpp"
#include "vision/output_set.hpp"

namespace {

namespace pr = procam::render;
namespace fs = std::filesystem;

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
  namespace cli = procam::cli;
  std::string calib, mesh, scene_text, out_text;
  std::array<double, 3> eye_mm{};
  double scene_scale = 1, fov = 60, ramp = 64;
  cv::Size eye_size;
  args.option("--calib", "FILE",
              "projector-camera calibration (procam calibrate YAML or another known layout); more "
              "may follow as arguments, one per projector",
              calib, cli::required());
  args.option("--mesh", "FILE", "display surface (.ply or .obj)", mesh, cli::required());
  args.option("--eye", "X,Y,Z", "viewer's eye position (mm, world frame)", eye_mm,
              cli::numbers<3>("X,Y,Z (three numbers in mm)"), cli::required());
  args.option("--scene", "FILE",
              "a 3D scene (.obj, .ply, .gltf, .glb) or an image (.png, .jpg) on a plane",
              scene_text, cli::required());
  args.option("--scene-scale", "S",
              "world units (mm) per unit of a 3D scene's file, e.g. 1000 for glTF's metres",
              scene_scale,
              cli::decimal(0, std::numeric_limits<double>::infinity(), "a positive number",
                           cli::Ends::kOpen),
              cli::byDefault("1"));
  args.option("--out", "DIR", "output directory (created if missing)", out_text, cli::required());
  args.option("--eye-size", "WxH", "desired image size", eye_size,
              cli::pixelSize(16, 8192, "WxH with 16 to 8192 pixels each, e.g. 1024x768"),
              cli::byDefault("1024x768"));
  args.option("--fov", "DEGREES", "the eye's horizontal field of view", fov,
              cli::decimal(1, 170, "degrees between 1 and 170", cli::Ends::kOpen),
              cli::byDefault("60"));
  args.option("--ramp", "PIXELS", "blend ramp width in projector pixels", ramp,
              cli::decimal(1, 1024, "pixels between 1 and 1024"), cli::byDefault("64"));
  args.positional("FILE", "further calibration files");
  if (auto rc = args.parse(argc, argv)) return *rc;
  const std::string prog = args.program();
  auto bad = [&](const std::string& message) {
    procam::cli::printError(prog, message);
    return procam::cli::kExitBadInput;
  };

  // Every input is read and checked before the GPU starts or anything is written.
  const glm::dvec3 eye(eye_mm[0], eye_mm[1], eye_mm[2]);
  std::vector<std::string> calib_files{calib};
  for (const auto& p : args.positionals()) calib_files.push_back(p);
  {
    std::vector<procam::cli::PathArg> inputs = {{"--mesh", mesh}, {"--scene", scene_text}};
    std::vector<procam::cli::PathArg> written;
    for (std::size_t i = 0; i < calib_files.size(); ++i) {
      inputs.push_back({"--calib", calib_files[i]});
      for (const char* kind : {"_frame.png", "_packed.png", "_blend.png"})
        written.push_back({"--out", fs::path(out_text) / ("projector" + std::to_string(i) + kind)});
    }
    if (auto clash = procam::cli::overlappingPaths(written, inputs)) return bad(*clash);
  }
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
  auto surface = pr::loadMesh(mesh);
  if (!surface) return bad("--mesh: " + surface.error());
  if (surface->indices.empty())
    return bad("--mesh: " + mesh + ": no triangles, expected a surface");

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

  const fs::path scene_path = scene_text;
  const std::string ext = lower(scene_path.extension().string());
  pr::Mesh scene;
  if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") {
    auto read = procam::vision::readImageFile(scene_path, cv::IMREAD_COLOR);
    if (!read) return bad("--scene: " + read.error());
    const cv::Mat image = std::move(*read);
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
    procam::cli::printError(prog, "slot plan: " + plan.error());
    return procam::cli::kExitFailure;
  }

  auto ctx = pr::EglContext::create();
  if (!ctx) {
    procam::cli::printError(prog, "EGL: " + ctx.error());
    return procam::cli::kExitFailure;
  }
  pr::RendererOptions options;
  options.eye_size = eye_size;
  options.blend.ramp_px = ramp;
  auto r = pr::Renderer::create(**ctx, setups, options);
  if (!r) return bad("--calib: " + r.error());
  pr::Renderer& ren = **r;
  auto step = [&](std::expected<void, std::string> ok, const char* what) {
    if (!ok) procam::cli::printError(prog, std::string(what) + ": " + ok.error());
    return ok.has_value();
  };
  if (!step(ren.setSurface(*surface), "surface") || !step(ren.setScene(scene), "scene") ||
      !step(ren.renderFrame(eye_view, plan->frame(0), 0), "frame"))
    return procam::cli::kExitFailure;

  const fs::path out = out_text;
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) return bad("--out: " + out.string() + ": " + ec.message());
  // Every projector's three pictures together or not at all.
  procam::vision::OutputSet outputs;
  std::vector<fs::path> written;
  for (int i = 0; i < ren.projectorCount(); ++i) {
    const std::string base = "projector" + std::to_string(i);
    cv::Mat packed_rgba = ren.packedFrame(i), packed_bgr;
    cv::cvtColor(packed_rgba, packed_bgr, cv::COLOR_RGBA2BGR);
    const std::pair<std::string, cv::Mat> files[] = {{base + "_frame.png", ren.driveImage(i)},
                                                     {base + "_packed.png", packed_bgr},
                                                     {base + "_blend.png", ren.blendMask16(i)}};
    for (const auto& [name, image] : files) {
      auto w = procam::vision::writeImageAtomically(outputs.stage(out / name), image);
      if (!w) {
        procam::cli::printError(prog, outputs.inTargetsWords(w.error()));
        return procam::cli::kExitFailure;
      }
      written.push_back(out / name);
    }
  }
  if (auto w = outputs.commit(); !w) {
    procam::cli::printError(prog, w.error());
    return procam::cli::kExitFailure;
  }
  for (const fs::path& f : written) std::printf("wrote %s\n", f.string().c_str());
  return procam::cli::kExitOk;
}

}  // namespace

PROCAM_COMMAND("render", "render one frame per projector: drive image, packed frame, blend mask",
               runRender);
