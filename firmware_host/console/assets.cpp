#include "firmware_host/console/assets.hpp"

namespace procam::console {

const EmbeddedAsset* findAsset(std::string_view name) {
  for (const auto& a : embeddedAssets())
    if (a.name == name) return &a;
  return nullptr;
}

std::string_view contentTypeFor(std::string_view name) {
  if (name.ends_with(".html")) return "text/html; charset=utf-8";
  if (name.ends_with(".js")) return "text/javascript; charset=utf-8";
  if (name.ends_with(".css")) return "text/css; charset=utf-8";
  if (name.ends_with(".svg")) return "image/svg+xml";
  return "application/octet-stream";
}

}  // namespace procam::console
