#pragma once
// The console's page, bundled into the binary (firmware_host/console/assets/, embedded at build
// time by embed_assets.cmake). The server answers only these names: no path from a request ever
// reaches the file system.
#include <span>
#include <string_view>

namespace procam::console {

struct EmbeddedAsset {
  std::string_view name;   // file name inside assets/ ("index.html")
  std::string_view bytes;  // the file's content
};

std::span<const EmbeddedAsset> embeddedAssets();
// The asset of that exact name, or nullptr.
const EmbeddedAsset* findAsset(std::string_view name);
// "text/html; charset=utf-8" and the like, from the name's extension.
std::string_view contentTypeFor(std::string_view name);

}  // namespace procam::console
