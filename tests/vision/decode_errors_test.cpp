// Bad input at the decoder's edge: missing or extra frames, mixed sizes, unsupported depths,
// unreadable and truncated files. Each gives one error naming the file or frame and what was
// expected, and nothing is written.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "tests/support/temp_dir.hpp"
#include "vision/decoder.hpp"
#include "vision/map_io.hpp"

namespace procam::vision {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

std::size_t entries(const fs::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

TEST(ReadErrors, NamesTheFileAndWhatWasExpected) {
  TempDir dir;
  auto missing_dir = listImages(dir.path() / "nope");
  ASSERT_FALSE(missing_dir);
  EXPECT_TRUE(contains(missing_dir.error(), "nope")) << missing_dir.error();

  const fs::path good = dir.path() / "a_01.png";
  ASSERT_TRUE(cv::imwrite(good.string(), cv::Mat(40, 50, CV_8U, cv::Scalar(100))));
  // Truncated: the first half of a valid PNG.
  std::vector<char> bytes(fs::file_size(good));
  std::ifstream(good, std::ios::binary)
      .read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  const fs::path truncated = dir.path() / "a_02.png";
  std::ofstream(truncated, std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  auto t = readCapture(truncated);
  ASSERT_FALSE(t);
  EXPECT_TRUE(contains(t.error(), "a_02.png")) << t.error();
  EXPECT_TRUE(contains(t.error(), "truncated")) << t.error();

  const fs::path text = dir.path() / "a_03.png";
  std::ofstream(text) << "not an image";
  auto x = readCapture(text);
  ASSERT_FALSE(x);
  EXPECT_TRUE(contains(x.error(), "a_03.png"));

  const fs::path floats = dir.path() / "a_04.tiff";
  ASSERT_TRUE(cv::imwrite(floats.string(), cv::Mat(40, 50, CV_32F, cv::Scalar(0.5))));
  auto f = readCapture(floats);
  ASSERT_FALSE(f);
  EXPECT_TRUE(contains(f.error(), "32-bit float")) << f.error();
  EXPECT_TRUE(contains(f.error(), "expected 8- or 16-bit")) << f.error();

  auto none = readCapture(dir.path() / "absent.png");
  ASSERT_FALSE(none);
  EXPECT_TRUE(contains(none.error(), "absent.png"));

  const fs::path other = dir.path() / "b_10.png";
  ASSERT_TRUE(cv::imwrite(other.string(), cv::Mat(41, 50, CV_8U, cv::Scalar(1))));
  const fs::path wide = dir.path() / "b_9.png";
  ASSERT_TRUE(cv::imwrite(wide.string(), cv::Mat(40, 50, CV_16U, cv::Scalar(1))));
  const std::vector<fs::path> mixed_size{good, other};
  auto ms = readCaptures(mixed_size);
  ASSERT_FALSE(ms);
  EXPECT_TRUE(contains(ms.error(), "b_10.png") && contains(ms.error(), "50x40")) << ms.error();
  const std::vector<fs::path> mixed_depth{good, wide};
  auto md = readCaptures(mixed_depth);
  ASSERT_FALSE(md);
  EXPECT_TRUE(contains(md.error(), "16-bit")) << md.error();

  // Natural order: b_9 before b_10.
  auto listed = listImages(dir.path());
  ASSERT_TRUE(listed);
  std::vector<std::string> names;
  for (const auto& p : *listed) names.push_back(p.filename().string());
  EXPECT_EQ(names, (std::vector<std::string>{"a_01.png", "a_02.png", "a_03.png", "a_04.tiff",
                                             "b_9.png", "b_10.png"}));
}

TEST(DecodeErrors, FrameCountSizeAndDepth) {
  const CodeSpec spec = *CodeSpec::make({.proj_width = 16, .proj_height = 8});
  const auto frames = *parseLayout("opencv", spec);
  std::vector<cv::Mat> caps(frames.size(), cv::Mat(6, 7, CV_8U, cv::Scalar(3)));
  EXPECT_TRUE(decode(spec, frames, caps, {}));

  auto fewer = decode(spec, frames, std::span(caps).first(caps.size() - 1), {});
  ASSERT_FALSE(fewer);
  EXPECT_TRUE(contains(fewer.error(), "expected " + std::to_string(frames.size())));

  auto mixed = caps;
  mixed[5] = cv::Mat(6, 8, CV_8U, cv::Scalar(3));
  auto m = decode(spec, frames, mixed, {});
  ASSERT_FALSE(m);
  EXPECT_TRUE(contains(m.error(), "capture 5") && contains(m.error(), "7x6")) << m.error();

  auto depth = caps;
  for (auto& c : depth) c = cv::Mat(6, 7, CV_32F, cv::Scalar(3));
  auto d = decode(spec, frames, depth, {});
  ASSERT_FALSE(d);
  EXPECT_TRUE(contains(d.error(), "8 or 16 bits")) << d.error();

  auto empty = caps;
  empty[2] = cv::Mat();
  EXPECT_FALSE(decode(spec, frames, empty, {}));

  DecodeOptions threshold;
  threshold.decision = BitDecision::kThreshold;
  const auto no_refs = *parseLayout("cols,rows", spec);
  std::vector<cv::Mat> fewer_caps(no_refs.size(), caps[0]);
  auto t = decode(spec, no_refs, fewer_caps, threshold);
  ASSERT_FALSE(t);
  EXPECT_TRUE(contains(t.error(), "white and black")) << t.error();
}

TEST(WriteErrors, NothingIsWrittenOnFailure) {
  TempDir dir;
  const fs::path out = dir.path() / "out";
  // A float map cannot be a PNG: found while encoding, before any file is created.
  const std::vector<OutputImage> bad{{"col.tiff", cv::Mat(4, 4, CV_32F, cv::Scalar(1)), {}},
                                     {"mask.png", cv::Mat(4, 4, CV_64FC2), {}}};
  auto r = writeOutputs(out, bad);
  ASSERT_FALSE(r);
  EXPECT_TRUE(contains(r.error(), "mask.png")) << r.error();
  EXPECT_FALSE(fs::exists(out / "col.tiff"));

  // A folder that cannot be created (a file is in the way).
  std::ofstream(dir.path() / "file") << "x";
  const std::vector<OutputImage> good{{"col.tiff", cv::Mat(4, 4, CV_32F, cv::Scalar(1)), {}}};
  auto blocked = writeOutputs(dir.path() / "file" / "sub", good);
  ASSERT_FALSE(blocked);
  EXPECT_TRUE(contains(blocked.error(), "file")) << blocked.error();

  // Success: the maps read back exactly, NaN included, and no temporary is left.
  cv::Mat map(3, 5, CV_32F, cv::Scalar(2.5));
  map.at<float>(1, 2) = std::numeric_limits<float>::quiet_NaN();
  const std::vector<OutputImage> ok{{"col.tiff", map, {}}, {"notes.yaml", {}, "a: 1\n"}};
  ASSERT_TRUE(writeOutputs(out, ok));
  EXPECT_EQ(entries(out), 2u);
  auto back = readMap(out / "col.tiff");
  ASSERT_TRUE(back) << back.error();
  EXPECT_TRUE(std::isnan(back->at<float>(1, 2)));
  EXPECT_EQ(back->at<float>(0, 0), 2.5f);
  EXPECT_FALSE(readMap(out / "notes.yaml"));
}

}  // namespace
}  // namespace procam::vision
