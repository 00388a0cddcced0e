#include "drivers/camera.hpp"

namespace procam::drivers {

std::string_view pixelFormatName(PixelFormat f) {
  switch (f) {
    case PixelFormat::Grey:
      return "GREY";
    case PixelFormat::Y16:
      return "Y16";
    case PixelFormat::Yuyv:
      return "YUYV";
  }
  return "?";
}

int bytesPerPixel(PixelFormat f) {
  switch (f) {
    case PixelFormat::Grey:
      return 1;
    case PixelFormat::Y16:
    case PixelFormat::Yuyv:
      return 2;
  }
  return 1;
}

}  // namespace procam::drivers
