#include "firmware_host/console/console_backend.hpp"

namespace procam::console {

std::string_view imageKindName(ImageKind kind) {
  switch (kind) {
    case ImageKind::Capture:
      return "capture";
    case ImageKind::ColumnMap:
      return "columns";
    case ImageKind::Depth:
      return "depth";
    case ImageKind::Coverage:
      return "coverage";
    case ImageKind::Blend:
      return "blend";
    case ImageKind::View:
      return "view";
  }
  return "?";
}

std::optional<ImageKind> parseImageKind(std::string_view name) {
  for (ImageKind k : kImageKinds)
    if (imageKindName(k) == name) return k;
  return std::nullopt;
}

bool imageIndexedByCamera(ImageKind kind) {
  return kind == ImageKind::Capture || kind == ImageKind::ColumnMap || kind == ImageKind::Depth;
}

}  // namespace procam::console
