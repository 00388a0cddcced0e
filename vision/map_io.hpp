#pragma once
// Files around decoding: capture folders in, per-pixel maps out (32-bit float TIFF with NaN where
// invalid, masks as PNG). Outputs are encoded in memory, written under temporary names and
// renamed, so a failed run never leaves a half-written file.
#include <cstddef>
#include <expected>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace procam::vision {

class OutputSet;

// Image files (png, tif, tiff, bmp, pgm, ppm, jpg, jpeg) in a folder, in natural order
// ("img2" before "img10").
std::expected<std::vector<std::filesystem::path>, std::string> listImages(
    const std::filesystem::path& dir);

// One capture as one channel of 8 or 16 bits (colour is converted to grey).
std::expected<cv::Mat, std::string> readCapture(const std::filesystem::path& file);

// Captures that must all have the same size and depth; progress(done, total) after each (called
// from one thread at a time, `done` counting up). PNG decoding is most of a folder's time (70 %
// of `procam decode` on the shared sample), so the files are decoded on `threads` threads (0:
// one per core, std::thread::hardware_concurrency): the images, their order and the message of a
// failure (the first failing file in order) are the same for every thread count.
std::expected<std::vector<cv::Mat>, std::string> readCaptures(
    std::span<const std::filesystem::path> files,
    const std::function<void(std::size_t, std::size_t)>& progress = {}, unsigned threads = 0);

// A per-pixel float map (CV_32FC1), as written by writeOutputs.
std::expected<cv::Mat, std::string> readMap(const std::filesystem::path& file);

struct OutputImage {
  std::string name;  // file name in the output folder; its extension picks the format
  cv::Mat image;
  std::string text;  // written as is when image is empty (a description beside the images)
};
// Creates `dir` if needed; encodes every image first, then writes each to a temporary name and
// renames them into place. On failure no temporary is left and no output is touched.
std::expected<void, std::string> writeOutputs(
    const std::filesystem::path& dir, std::span<const OutputImage> images,
    const std::function<void(std::size_t, std::size_t)>& progress = {});

// The same images staged into a command's `outputs`, which puts them in place with its other
// files (output_set.hpp); nothing is in place until it commits.
std::expected<void, std::string> stageOutputs(
    const std::filesystem::path& dir, std::span<const OutputImage> images, OutputSet& outputs,
    const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace procam::vision
