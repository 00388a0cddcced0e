#include "render/renderer.hpp"

#include <opencv2/imgproc.hpp>

namespace procam::render {

std::expected<std::unique_ptr<Renderer>, std::string> Renderer::create(
    const EglContext& context, std::vector<ProjectorSetup> projectors,
    const RendererOptions& options) {
  if (auto ok = context.makeCurrent(); !ok) return std::unexpected(ok.error());
  if (projectors.empty()) return std::unexpected("renderer: no projectors, expected at least one");
  std::unique_ptr<Renderer> r(new Renderer);
  r->options_ = options;
  auto sp = ScenePass::create();
  if (!sp) return std::unexpected(sp.error());
  r->scene_pass_ = std::move(*sp);
  auto pp = ProjectivePass::create();
  if (!pp) return std::unexpected(pp.error());
  r->projective_pass_ = std::move(*pp);
  auto cp = CompositePass::create();
  if (!cp) return std::unexpected(cp.error());
  r->composite_pass_ = std::move(*cp);
  auto bp = BitplanePacker::create();
  if (!bp) return std::unexpected(bp.error());
  r->packer_ = std::move(*bp);
  if (options.blend_enabled && projectors.size() > 1) {
    auto bb = BlendMaskBuilder::create(static_cast<int>(projectors.size()));
    if (!bb) return std::unexpected(bb.error());
    r->blend_builder_ = std::move(*bb);
  }

  int atlas_width = 0, atlas_height = 0;
  for (std::size_t i = 0; i < projectors.size(); ++i) {
    ProjectorSetup& s = projectors[i];
    const std::string what =
        "projector " + std::to_string(i) + (s.name.empty() ? "" : " (" + s.name + ")");
    if (auto ok = s.model.validate(what); !ok) return std::unexpected(ok.error());
    if (auto ok = s.world_to_projector.validate(what); !ok) return std::unexpected(ok.error());
    if (s.model.size.width <= 0 || s.model.size.height <= 0)
      return std::unexpected(what + ": image size " + std::to_string(s.model.size.width) + "x" +
                             std::to_string(s.model.size.height) +
                             ", expected the projector's resolution");
    Projector p;
    p.setup = s;
    p.warp = LensWarp::make(s.model);
    p.ideal = pinholeFromModel(s.model, s.world_to_projector, p.warp.margin_px);
    auto ci = CompositeInputs::make(s.model.size, p.warp, s.response);
    if (!ci) return std::unexpected(what + ": " + ci.error());
    p.composite = std::move(*ci);
    auto t2 = makeRenderTarget(p.ideal.size(), GL_SRGB8_ALPHA8, true);
    if (!t2) return std::unexpected(what + ": " + t2.error());
    p.pass2 = std::move(*t2);
    auto td = makeRenderTarget(s.model.size, GL_RGBA8, false, Filter::Nearest);
    if (!td) return std::unexpected(what + ": " + td.error());
    p.drive = std::move(*td);
    atlas_width += s.model.size.width;
    atlas_height = std::max(atlas_height, s.model.size.height);
    r->projectors_.push_back(std::move(p));
  }
  auto atlas = makeRenderTarget({atlas_width, atlas_height}, GL_RGBA8, false, Filter::Nearest);
  if (!atlas) return std::unexpected("scanout atlas: " + atlas.error());
  r->atlas_ = std::move(*atlas);
  auto desired = makeRenderTarget(options.eye_size, GL_SRGB8_ALPHA8, true);
  if (!desired) return std::unexpected("desired image: " + desired.error());
  r->desired_ = std::move(*desired);
  auto eye_surface = makeRenderTarget(options.eye_size, GL_RGBA8, true, Filter::Nearest);
  if (!eye_surface) return std::unexpected("eye surface depth: " + eye_surface.error());
  r->eye_surface_ = std::move(*eye_surface);
  return r;
}

void Renderer::fitDepth(PinholeView& view) const {
  std::vector<glm::dvec3> points;
  if (surface_) points.insert(points.end(), surface_->bounds().begin(), surface_->bounds().end());
  if (scene_) points.insert(points.end(), scene_->bounds().begin(), scene_->bounds().end());
  fitDepthRange(view, points);
}

std::expected<void, std::string> Renderer::setSurface(const Mesh& surface) {
  auto g = GpuMesh::upload(surface);
  if (!g) return std::unexpected("surface: " + g.error());
  surface_ = std::move(*g);
  std::vector<PinholeView> views;
  for (auto& p : projectors_) {
    // Projector depth ranges enclose the surface only (pass 2 draws nothing else).
    fitDepthRange(p.ideal, {surface_->bounds().begin(), surface_->bounds().end()});
    views.push_back(p.ideal);
    p.mask.reset();
  }
  if (blend_builder_) {
    auto masks = blend_builder_->compute(scene_pass_, *surface_, views, options_.blend);
    if (!masks) return std::unexpected(masks.error());
    for (std::size_t i = 0; i < projectors_.size(); ++i)
      projectors_[i].mask = std::move((*masks)[i]);
  }
  return checkGl("set surface");
}

std::expected<void, std::string> Renderer::setScene(const Mesh& scene) {
  auto g = GpuMesh::upload(scene);
  if (!g) return std::unexpected("scene: " + g.error());
  scene_ = std::move(*g);
  return {};
}

std::expected<void, std::string> Renderer::setAttenuation(int projector, const cv::Mat& gain) {
  if (projector < 0 || projector >= projectorCount())
    return std::unexpected("attenuation: projector " + std::to_string(projector) + " out of range");
  Projector& p = projectors_[static_cast<std::size_t>(projector)];
  if (gain.type() != CV_32FC1 || gain.size() != p.ideal.size())
    return std::unexpected("attenuation of projector " + std::to_string(projector) +
                           ": expected CV_32F " + std::to_string(p.ideal.width) + "x" +
                           std::to_string(p.ideal.height) + " (its ideal canvas)");
  cv::Mat g8;
  gain.convertTo(g8, CV_8U, 255.0);
  auto t = uploadColor(g8, false);
  if (!t) return std::unexpected(t.error());
  p.composite.attenuation = std::move(*t);
  return {};
}

std::expected<void, std::string> Renderer::setCodes(int projector, const cv::Mat& words) {
  if (projector < 0 || projector >= projectorCount())
    return std::unexpected("codes: projector " + std::to_string(projector) + " out of range");
  Projector& p = projectors_[static_cast<std::size_t>(projector)];
  if (words.type() != CV_32SC1 || words.size() != p.setup.model.size)
    return std::unexpected("codes of projector " + std::to_string(projector) +
                           ": expected CV_32SC1 of the projector's size " +
                           std::to_string(p.setup.model.size.width) + "x" +
                           std::to_string(p.setup.model.size.height));
  auto t = uploadWords(words);
  if (!t) return std::unexpected(t.error());
  p.codes = std::move(*t);
  return {};
}

std::expected<void, std::string> Renderer::renderDesired(const PinholeView& eye) {
  if (!scene_) return std::unexpected("render: no scene set (setScene)");
  if (!surface_) return std::unexpected("render: no display surface set (setSurface)");
  if (eye.size() != options_.eye_size)
    return std::unexpected("render: eye view " + std::to_string(eye.width) + "x" +
                           std::to_string(eye.height) + ", the renderer was made for " +
                           std::to_string(options_.eye_size.width) + "x" +
                           std::to_string(options_.eye_size.height));
  eye_ = eye;
  fitDepth(eye_);
  scene_pass_.drawScene(*scene_, eye_, options_.shading, desired_, cv::Rect({0, 0}, eye_.size()));
  // The surface's depth map gets its own range (the surface only): pass 2's visibility test is
  // then as precise as the surface allows, however deep the scene is.
  eye_surface_view_ = eye;
  fitDepthRange(eye_surface_view_, {surface_->bounds().begin(), surface_->bounds().end()});
  scene_pass_.drawDepth(*surface_, eye_surface_view_, eye_surface_);
  return checkGl("pass 1");
}

std::expected<void, std::string> Renderer::renderProjectors() {
  for (auto& p : projectors_) {
    projective_pass_.draw(*surface_, p.ideal, eye_surface_view_, desired_.color, eye_surface_.color,
                          p.pass2);
    composite_pass_.draw(p.composite, p.pass2.color, p.mask ? &p.mask->alpha_target.color : nullptr,
                         p.drive, cv::Rect({0, 0}, p.setup.model.size));
  }
  return checkGl("pass 2 and composite");
}

std::expected<void, std::string> Renderer::pack(const sched::FramePlan& plan, std::int64_t frame) {
  if (plan.projectors.size() < projectors_.size())
    return std::unexpected("pack: the frame plan has " + std::to_string(plan.projectors.size()) +
                           " projectors, the renderer " + std::to_string(projectors_.size()));
  for (std::size_t i = 0; i < projectors_.size(); ++i) {
    Projector& p = projectors_[i];
    auto table = PackedSlotTable::make(plan.projectors[i]);
    if (!table) return std::unexpected("projector " + std::to_string(i) + ": " + table.error());
    p.table = std::move(*table);
    packer_.draw(p.drive.color, p.codes.name ? &p.codes : nullptr, *p.table, frame, atlas_,
                 atlasViewport(static_cast<int>(i)));
  }
  return checkGl("packing");
}

std::expected<void, std::string> Renderer::renderFrame(const PinholeView& eye,
                                                       const sched::FramePlan& plan,
                                                       std::int64_t frame) {
  if (auto ok = renderDesired(eye); !ok) return ok;
  if (auto ok = renderProjectors(); !ok) return ok;
  return pack(plan, frame);
}

std::expected<void, std::string> Renderer::renderStereoFrame(const StereoEyes& eyes,
                                                             const sched::FramePlan& plan,
                                                             std::int64_t frame) {
  return renderFrame(eyes.of(eyeOfFrame(frame)), plan, frame);
}

const PinholeView& Renderer::idealView(int projector) const {
  return projectors_[static_cast<std::size_t>(projector)].ideal;
}

cv::Rect Renderer::atlasViewport(int projector) const {
  int x = 0;
  for (int i = 0; i < projector; ++i)
    x += projectors_[static_cast<std::size_t>(i)].setup.model.size.width;
  return cv::Rect({x, 0}, projectors_[static_cast<std::size_t>(projector)].setup.model.size);
}

cv::Mat Renderer::desiredImage() const {
  cv::Mat bgr;
  cv::cvtColor(readRgba(desired_), bgr, cv::COLOR_RGBA2BGR);
  return bgr;
}

cv::Mat Renderer::idealImage(int projector) const {
  return readRgba(projectors_[static_cast<std::size_t>(projector)].pass2);
}

cv::Mat Renderer::driveImage(int projector) const {
  cv::Mat bgr;
  cv::cvtColor(readRgba(projectors_[static_cast<std::size_t>(projector)].drive), bgr,
               cv::COLOR_RGBA2BGR);
  return bgr;
}

cv::Mat Renderer::packedFrame(int projector) const {
  return readRgba(atlas_, atlasViewport(projector));
}

cv::Mat Renderer::blendAlpha(int projector) const {
  const Projector& p = projectors_[static_cast<std::size_t>(projector)];
  if (p.mask) return p.mask->alpha.clone();
  // Without blending a projector gives full light wherever it reaches the surface.
  cv::Mat a(p.ideal.size(), CV_32F, cv::Scalar(1));
  return a;
}

cv::Mat Renderer::blendWeight(int projector) const {
  const Projector& p = projectors_[static_cast<std::size_t>(projector)];
  return p.mask ? p.mask->weight.clone() : cv::Mat();
}

cv::Mat Renderer::blendMask16(int projector) const {
  const Projector& p = projectors_[static_cast<std::size_t>(projector)];
  cv::Mat device = p.warp.toDevice(blendAlpha(projector));
  cv::Mat out;
  device.convertTo(out, CV_16U, 65535.0);
  return out;
}

const PackedSlotTable* Renderer::slotTable(int projector) const {
  const auto& t = projectors_[static_cast<std::size_t>(projector)].table;
  return t ? &*t : nullptr;
}

Mesh desktopPlane(const cv::Mat& image, const PinholeView& eye, double distance) {
  Mesh m;
  const glm::dmat4 device_to_world = glm::inverse(eye.world_to_device);
  const double us[2] = {-0.5, eye.width - 0.5}, vs[2] = {-0.5, eye.height - 0.5};
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      const glm::dvec4 d((us[i] - eye.cx) / eye.fx * distance, (vs[j] - eye.cy) / eye.fy * distance,
                         distance, 1.0);
      m.positions.emplace_back(glm::dvec3(device_to_world * d));
      m.uvs.emplace_back(static_cast<float>(i), static_cast<float>(j));
    }
  m.indices = {0, 1, 3, 0, 3, 2};
  m.texture = image;
  return m;
}

}  // namespace procam::render
