#pragma once
// The console's pictures of a surface model and the code maps it was built from, shared by the
// console's own scans (SimUnitConsole) and the running job (JobConsole):
//   columns   per camera: the decoded projector column at each camera pixel, each pixel from the
//             lowest-numbered projector that lit it (false colour, invalid black);
//   depth     per camera: the model's fused points, distance along the camera's axis (mm);
//   coverage  per projector: the projector pixels some camera decoded (where its light lands on
//             a surface a camera sees), white, closed over the gaps between camera samples.
#include <expected>
#include <span>
#include <string>
#include <vector>

#include "firmware_host/console/picture_store.hpp"
#include "firmware_host/surface_model/surface_model.hpp"
#include "hw/unit_description.hpp"

namespace procam::console {

std::expected<void, std::string> publishModelPictures(PictureStore& store,
                                                      const hw::UnitDescription& unit,
                                                      std::span<const unit::CodeMaps> maps,
                                                      const unit::SurfaceModel& model);

// The model's own reference maps, every camera-projector pair it holds.
std::vector<unit::CodeMaps> modelMaps(const unit::SurfaceModel& model);

}  // namespace procam::console
