#include "vision/map_io.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <fstream>
#include <mutex>
#include <system_error>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vision/image_file.hpp"
#include "vision/output_set.hpp"

namespace procam::vision {

namespace fs = std::filesystem;

namespace {

bool isImageName(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* e : {".png", ".tif", ".tiff", ".bmp", ".pgm", ".ppm", ".jpg", ".jpeg"})
    if (ext == e) return true;
  return false;
}

// Natural order: runs of digits compare as numbers.
bool naturalLess(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    const bool da = std::isdigit(static_cast<unsigned char>(a[i])) != 0;
    const bool db = std::isdigit(static_cast<unsigned char>(b[j])) != 0;
    if (da && db) {
      std::size_t ie = i, je = j;
      while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
      while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
      std::string_view na(a.data() + i, ie - i), nb(b.data() + j, je - j);
      while (na.size() > 1 && na.front() == '0') na.remove_prefix(1);
      while (nb.size() > 1 && nb.front() == '0') nb.remove_prefix(1);
      if (na.size() != nb.size()) return na.size() < nb.size();
      if (na != nb) return na < nb;
      i = ie, j = je;
      continue;
    }
    if (a[i] != b[j]) return a[i] < b[j];
    ++i, ++j;
  }
  return a.size() - i < b.size() - j;
}

const char* depthName(int depth) {
  switch (depth) {
    case CV_8U:
      return "8-bit unsigned";
    case CV_8S:
      return "8-bit signed";
    case CV_16U:
      return "16-bit unsigned";
    case CV_16S:
      return "16-bit signed";
    case CV_32S:
      return "32-bit integer";
    case CV_32F:
      return "32-bit float";
    case CV_64F:
      return "64-bit float";
  }
  return "unknown";
}

}  // namespace

std::expected<std::vector<fs::path>, std::string> listImages(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    return std::unexpected(dir.string() + ": not a folder, expected a folder of captures");
  std::vector<fs::path> files;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file(ec) && isImageName(it->path())) files.push_back(it->path());
  if (ec) return std::unexpected(dir.string() + ": cannot list (" + ec.message() + ")");
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
    return naturalLess(a.filename().string(), b.filename().string());
  });
  return files;
}

std::expected<cv::Mat, std::string> readCapture(const fs::path& file) {
  const std::string name = file.string();
  try {
    auto read = readImageFile(file, cv::IMREAD_UNCHANGED);
    if (!read) return std::unexpected(read.error());
    cv::Mat img = std::move(*read);
    if (img.empty())
      return std::unexpected(name +
                             ": cannot decode (unreadable, truncated or not an image), "
                             "expected a PNG, TIFF or other image");
    if (img.depth() != CV_8U && img.depth() != CV_16U)
      return std::unexpected(name + ": " + depthName(img.depth()) +
                             " samples, expected 8- or 16-bit unsigned");
    if (img.channels() == 3) {
      cv::cvtColor(img, img, cv::COLOR_BGR2GRAY);
    } else if (img.channels() == 4) {
      cv::cvtColor(img, img, cv::COLOR_BGRA2GRAY);
    } else if (img.channels() != 1) {
      return std::unexpected(name + ": " + std::to_string(img.channels()) +
                             " channels, expected 1 (grey), 3 or 4 (colour)");
    }
    return img;
  } catch (const cv::Exception&) {
    return std::unexpected(name +
                           ": cannot convert, expected an 8- or 16-bit grey or colour image");
  }
}

std::expected<std::vector<cv::Mat>, std::string> readCaptures(
    std::span<const fs::path> files, const std::function<void(std::size_t, std::size_t)>& progress,
    unsigned threads) {
  std::vector<std::expected<cv::Mat, std::string>> read(files.size(), cv::Mat());
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, files.size()));
  // Workers take the next file from a shared counter, so a slow file does not hold up a fixed
  // share; each result goes to its own index, so the order does not depend on who read what.
  std::atomic<std::size_t> next{0};
  std::mutex progress_mutex;
  std::size_t done = 0;
  auto work = [&] {
    for (std::size_t i = next++; i < files.size(); i = next++) {
      read[i] = readCapture(files[i]);
      if (progress) {
        const std::lock_guard lock(progress_mutex);
        progress(++done, files.size());
      }
    }
  };
  {
    std::vector<std::jthread> pool;
    for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
  }  // joined here
  std::vector<cv::Mat> out;
  out.reserve(files.size());
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (!read[i]) return std::unexpected(read[i].error());
    const cv::Mat& img = *read[i];
    if (!out.empty() && (img.size() != out.front().size() || img.depth() != out.front().depth()))
      return std::unexpected(files[i].string() + ": " + std::to_string(img.cols) + "x" +
                             std::to_string(img.rows) + " " + depthName(img.depth()) +
                             ", expected " + std::to_string(out.front().cols) + "x" +
                             std::to_string(out.front().rows) + " " +
                             depthName(out.front().depth()) + " like " + files[0].string());
    out.push_back(std::move(*read[i]));
  }
  return out;
}

std::expected<cv::Mat, std::string> readMap(const fs::path& file) {
  const std::string name = file.string();
  try {
    auto read = readImageFile(file, cv::IMREAD_UNCHANGED);
    if (!read) return std::unexpected(read.error());
    const cv::Mat m = std::move(*read);
    if (m.empty())
      return std::unexpected(name + ": cannot decode, expected a 32-bit float TIFF map");
    if (m.type() != CV_32FC1)
      return std::unexpected(name + ": " + std::to_string(m.channels()) + " channel(s) of " +
                             depthName(m.depth()) + ", expected one 32-bit float channel");
    return m;
  } catch (const cv::Exception&) {
    return std::unexpected(name + ": cannot decode, expected a 32-bit float TIFF map");
  }
}

std::expected<void, std::string> stageOutputs(
    const fs::path& dir, std::span<const OutputImage> images, OutputSet& outputs,
    const std::function<void(std::size_t, std::size_t)>& progress) {
  std::vector<std::vector<std::uint8_t>> encoded(images.size());
  for (std::size_t i = 0; i < images.size(); ++i) {
    const fs::path target = dir / images[i].name;
    if (images[i].image.empty()) {
      encoded[i].assign(images[i].text.begin(), images[i].text.end());
      continue;
    }
    try {
      if (!cv::imencode(target.extension().string(), images[i].image, encoded[i]))
        return std::unexpected(target.string() + ": cannot encode, expected a format that " +
                               "holds this image type");
    } catch (const cv::Exception&) {
      return std::unexpected(target.string() + ": cannot encode, expected an image type the " +
                             target.extension().string() + " format holds");
    }
    if (progress) progress(i + 1, images.size());
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return std::unexpected(dir.string() + ": cannot create (" + ec.message() + ")");
  for (std::size_t i = 0; i < images.size(); ++i) {
    const fs::path staged = outputs.stage(dir / images[i].name);
    std::ofstream out(staged, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(encoded[i].data()),
              static_cast<std::streamsize>(encoded[i].size()));
    out.close();
    if (!out)
      return std::unexpected((dir / images[i].name).string() +
                             ": cannot write, expected a writable folder with room");
  }
  return {};
}

std::expected<void, std::string> writeOutputs(
    const fs::path& dir, std::span<const OutputImage> images,
    const std::function<void(std::size_t, std::size_t)>& progress) {
  OutputSet outputs;
  if (auto staged = stageOutputs(dir, images, outputs, progress); !staged) return staged;
  return outputs.commit();
}

}  // namespace procam::vision
