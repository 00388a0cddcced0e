#pragma once
// Images procam is given (captures, float maps, point maps, textures, desktop pictures) read
// through readInputFile (a regular file of at most kMaxImageFileBytes) and decoded from memory;
// a decoded image larger than kMaxImageSide a side or kMaxImagePixels in all is refused.
#include <expected>
#include <filesystem>
#include <string>

#include <opencv2/core/mat.hpp>

namespace procam::vision {

// `flags` as cv::imread's. An empty Mat when the bytes are no image OpenCV decodes (the caller
// says what it expected); an error when the file cannot be read or the image is too large.
std::expected<cv::Mat, std::string> readImageFile(const std::filesystem::path& path, int flags);

// "PATH: image WxH: expected at most ..." when `size` passes the bounds, else empty.
std::string imageSizeProblem(const std::string& name, int width, int height);

}  // namespace procam::vision
