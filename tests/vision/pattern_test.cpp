// Codes, layouts and pattern generation; round trip of generated patterns through the decoder.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "vision/code_pattern.hpp"
#include "vision/decoder.hpp"
#include "vision/gray_code.hpp"
#include "vision/sequence_layout.hpp"

namespace procam::vision {
namespace {

CodeSpec spec(CodeParams p) {
  auto s = CodeSpec::make(p);
  EXPECT_TRUE(s.has_value()) << s.error();
  return *s;
}

TEST(GrayCode, NeighboursDifferInOneBitAndInvert) {
  for (std::uint32_t v = 0; v < 65536; ++v) {
    ASSERT_EQ(fromGray(toGray(v)), v);
    if (v > 0) {
      const std::uint32_t diff = toGray(v) ^ toGray(v - 1);
      ASSERT_EQ(std::popcount(diff), 1);
      ASSERT_EQ(diff, 1u << grayEdgeBit(v));
    }
  }
  EXPECT_EQ(bitsFor(1), 1);
  EXPECT_EQ(bitsFor(2), 1);
  EXPECT_EQ(bitsFor(3), 2);
  EXPECT_EQ(bitsFor(768), 10);
  EXPECT_EQ(bitsFor(1024), 10);
  EXPECT_EQ(bitsFor(1025), 11);
}

TEST(CodeSpec, ResolvesBitsStepAndCentring) {
  const CodeSpec s = spec({.proj_width = 1024, .proj_height = 768});
  EXPECT_EQ(s.axis(Axis::kCols).bits, 10);
  EXPECT_EQ(s.axis(Axis::kRows).bits, 10);
  EXPECT_EQ(s.axis(Axis::kRows).last_code, 767u);
  const CodeSpec st = spec({.proj_width = 2048, .proj_height = 1536, .step = 2});
  EXPECT_EQ(st.axis(Axis::kCols).bits, 10);
  EXPECT_DOUBLE_EQ(st.axis(Axis::kCols).centreOf(5), 10.5);
  const CodeSpec c = spec({.proj_width = 1000, .proj_height = 700, .centred = true});
  EXPECT_EQ(c.axis(Axis::kCols).offset, 12);
  EXPECT_EQ(c.axis(Axis::kCols).codeAt(0), 12u);
  EXPECT_EQ(c.axis(Axis::kRows).offset, 162);
  EXPECT_DOUBLE_EQ(c.axis(Axis::kCols).centreOf(12), 0.0);
  const CodeSpec extra = spec({.proj_width = 100, .proj_height = 100, .bits_cols = 16});
  EXPECT_EQ(extra.axis(Axis::kCols).bits, 16);
}

TEST(CodeSpec, RefusesBadRequestsNamingTheField) {
  auto too_few = CodeSpec::make({.proj_width = 1024, .proj_height = 768, .bits_cols = 8});
  ASSERT_FALSE(too_few);
  EXPECT_NE(too_few.error().find("bits_cols = 8"), std::string::npos) << too_few.error();
  auto bad_step = CodeSpec::make({.proj_width = 1024, .proj_height = 768, .step = 0});
  ASSERT_FALSE(bad_step);
  EXPECT_NE(bad_step.error().find("step = 0"), std::string::npos);
  EXPECT_FALSE(CodeSpec::make({.proj_width = 0, .proj_height = 768}));
  EXPECT_FALSE(CodeSpec::make({.proj_width = 10, .proj_height = 10, .bits_rows = 17}));
  EXPECT_FALSE(CodeSpec::make({.proj_width = 10, .proj_height = 10, .cols = false, .rows = false}));
  EXPECT_FALSE(CodeSpec::make({.proj_width = 65536, .proj_height = 8}).has_value() &&
               false);  // 16 bits at step 1 cover 65536: accepted
  EXPECT_TRUE(CodeSpec::make({.proj_width = 65536, .proj_height = 8}));
}

TEST(Layout, PresetsExpandInOrder) {
  const CodeSpec s = spec({.proj_width = 1024, .proj_height = 768});
  auto f = parseLayout("opencv", s);
  ASSERT_TRUE(f) << f.error();
  ASSERT_EQ(f->size(), 42u);
  EXPECT_EQ((*f)[0], (FrameTag{FrameRole::kPattern, Axis::kCols, 9}));
  EXPECT_EQ((*f)[1], (FrameTag{FrameRole::kComplement, Axis::kCols, 9}));
  EXPECT_EQ((*f)[19], (FrameTag{FrameRole::kComplement, Axis::kCols, 0}));
  EXPECT_EQ((*f)[20], (FrameTag{FrameRole::kPattern, Axis::kRows, 9}));
  EXPECT_EQ((*f)[40].role, FrameRole::kWhite);
  EXPECT_EQ((*f)[41].role, FrameRole::kBlack);

  const CodeSpec cols = spec({.proj_width = 1024, .proj_height = 768, .rows = false});
  auto wb = parseLayout("refs-cols", cols);
  ASSERT_TRUE(wb) << wb.error();
  ASSERT_EQ(wb->size(), 12u);
  EXPECT_EQ((*wb)[0].role, FrameRole::kWhite);
  EXPECT_EQ((*wb)[1].role, FrameRole::kBlack);
  EXPECT_EQ((*wb)[2], (FrameTag{FrameRole::kPattern, Axis::kCols, 9}));
  EXPECT_EQ((*wb)[11], (FrameTag{FrameRole::kPattern, Axis::kCols, 0}));
  for (const auto& p : layoutPresets()) EXPECT_FALSE(p.description.empty());
}

TEST(Layout, ItemsSplitAndSingleFrames) {
  const CodeSpec s = spec({.proj_width = 8, .proj_height = 4});
  auto f = parseLayout("white, black, cols:split, row1, row1~, row0~, row0", s);
  ASSERT_TRUE(f) << f.error();
  ASSERT_EQ(f->size(), 12u);
  EXPECT_EQ((*f)[2], (FrameTag{FrameRole::kPattern, Axis::kCols, 2}));
  EXPECT_EQ((*f)[5], (FrameTag{FrameRole::kComplement, Axis::kCols, 2}));
  EXPECT_EQ((*f)[10], (FrameTag{FrameRole::kComplement, Axis::kRows, 0}));
  EXPECT_EQ(withoutComplements("opencv"), "cols:plain,rows:plain,white,black");
}

// A skipped frame keeps its place in the order and stands for nothing; skips may repeat, and
// cols:pairs-skip reads a set with complements as the plain code.
TEST(Layout, SkipItemsKeepTheirPlaces) {
  const CodeSpec s = spec({.proj_width = 8, .proj_height = 4});
  auto f = parseLayout("white, skip, black, cols:pairs-skip, skip, rows:plain", s);
  ASSERT_TRUE(f) << f.error();
  ASSERT_EQ(f->size(), 2u + 1 + 6 + 1 + 2);
  EXPECT_EQ((*f)[1].role, FrameRole::kSkip);
  EXPECT_EQ((*f)[2].role, FrameRole::kBlack);
  EXPECT_EQ((*f)[3], (FrameTag{FrameRole::kPattern, Axis::kCols, 2}));
  EXPECT_EQ((*f)[4].role, FrameRole::kSkip);
  EXPECT_EQ((*f)[5], (FrameTag{FrameRole::kPattern, Axis::kCols, 1}));
  EXPECT_EQ((*f)[8].role, FrameRole::kSkip);
  EXPECT_EQ((*f)[9].role, FrameRole::kSkip);
  EXPECT_EQ((*f)[10], (FrameTag{FrameRole::kPattern, Axis::kRows, 1}));
  EXPECT_EQ(frameName((*f)[1]), "skip");
  // Without references a skipped complement leaves the bit undecidable.
  auto undecidable = parseLayout("cols:pairs-skip,rows", s);
  ASSERT_FALSE(undecidable);
  EXPECT_NE(undecidable.error().find("no complement"), std::string::npos) << undecidable.error();
  EXPECT_FALSE(parseLayout("white,black,cols:pairs-skipped,rows", s));
  EXPECT_EQ(withoutComplements("cols:pairs-skip,rows,white,black"),
            "cols:plain,rows:plain,white,black");
  // Projected, a skipped frame is dark.
  const auto planes = renderSequence(s, *f);
  EXPECT_EQ(cv::countNonZero(planes[1]), 0);
}

TEST(Layout, RefusesIncompleteOrRepeatedFrames) {
  const CodeSpec s = spec({.proj_width = 8, .proj_height = 4});
  auto missing_bit = parseLayout("cols,row1,row1~", s);
  ASSERT_FALSE(missing_bit);
  EXPECT_NE(missing_bit.error().find("row0"), std::string::npos) << missing_bit.error();
  auto no_refs = parseLayout("cols:plain,rows", s);
  ASSERT_FALSE(no_refs);
  EXPECT_NE(no_refs.error().find("col0"), std::string::npos) << no_refs.error();
  auto twice = parseLayout("cols,cols,rows", s);
  ASSERT_FALSE(twice);
  EXPECT_NE(twice.error().find("repeats"), std::string::npos);
  EXPECT_FALSE(parseLayout("cols,rows,white", s));
  EXPECT_FALSE(parseLayout("cols,rows,col7", s));
  EXPECT_FALSE(parseLayout("cols,rows,bogus", s));
  EXPECT_FALSE(parseLayout("", s));
  EXPECT_FALSE(parseLayout("cols,,rows", s));
}

TEST(Layout, SequenceFileRoundTrip) {
  const CodeSpec s = spec({.proj_width = 640,
                           .proj_height = 480,
                           .family = CodeFamily::kBinary,
                           .step = 4,
                           .centred = true});
  const auto path = std::filesystem::temp_directory_path() /
                    ("procam_seq_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(path) << sequenceFileText(s, "refs-pairs");
  auto file = readSequenceFile(path);
  std::filesystem::remove(path);
  ASSERT_TRUE(file) << file.error();
  ASSERT_TRUE(file->code.has_value());
  EXPECT_EQ(file->code->proj_width, 640);
  EXPECT_EQ(file->code->step, 4);
  EXPECT_EQ(file->code->family, CodeFamily::kBinary);
  EXPECT_TRUE(file->code->centred);
  auto again = CodeSpec::make(*file->code);
  ASSERT_TRUE(again);
  auto a = parseLayout(file->layout, *again);
  auto b = parseLayout("refs-pairs", s);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(*a, *b);
  EXPECT_FALSE(readSequenceFile("/nonexistent/procam.yaml"));
}

TEST(Render, PlanesFollowTheCode) {
  const CodeSpec s = spec({.proj_width = 37, .proj_height = 11, .step = 3, .centred = true});
  for (const Axis axis : {Axis::kCols, Axis::kRows}) {
    for (int bit = 0; bit < s.axis(axis).bits; ++bit) {
      const cv::Mat p = s.renderPlane(axis, bit, false);
      const cv::Mat c = s.renderPlane(axis, bit, true);
      ASSERT_EQ(p.size(), cv::Size(37, 11));
      for (int y = 0; y < p.rows; ++y)
        for (int x = 0; x < p.cols; ++x) {
          const int pix = axis == Axis::kCols ? x : y;
          const bool on = (toGray(s.axis(axis).codeAt(pix)) >> bit) & 1u;
          ASSERT_EQ(p.at<std::uint8_t>(y, x), on ? 255 : 0);
          ASSERT_EQ(c.at<std::uint8_t>(y, x), on ? 0 : 255);
        }
    }
  }
}

// Decoding the projected images themselves must give back every projector pixel's stripe.
struct RoundTrip {
  int width, height, step;
  CodeFamily family;
  bool centred;
  const char* layout;
};

class RoundTripTest : public testing::TestWithParam<RoundTrip> {};

TEST_P(RoundTripTest, DecodesEveryProjectorPixelExactly) {
  const RoundTrip& rt = GetParam();
  const CodeSpec s = spec({.proj_width = rt.width,
                           .proj_height = rt.height,
                           .family = rt.family,
                           .step = rt.step,
                           .centred = rt.centred});
  auto frames = parseLayout(rt.layout, s);
  ASSERT_TRUE(frames) << frames.error();
  const auto images = renderSequence(s, *frames);
  for (const bool subpixel : {false, true}) {
    DecodeOptions options;
    options.subpixel = subpixel;
    auto maps = decode(s, *frames, images, options);
    ASSERT_TRUE(maps) << maps.error();
    EXPECT_EQ(cv::countNonZero(maps->mask), rt.width * rt.height);
    for (int y = 0; y < rt.height; ++y)
      for (int x = 0; x < rt.width; ++x) {
        const double cx = s.axis(Axis::kCols).centreOf(s.axis(Axis::kCols).codeAt(x));
        const double cy = s.axis(Axis::kRows).centreOf(s.axis(Axis::kRows).codeAt(y));
        if (!subpixel) {
          ASSERT_EQ(maps->col.at<float>(y, x), static_cast<float>(cx)) << x << "," << y;
          ASSERT_EQ(maps->row.at<float>(y, x), static_cast<float>(cy)) << x << "," << y;
        } else {
          // Sharp edges put every pixel inside its own stripe.
          ASSERT_LE(std::abs(maps->col.at<float>(y, x) - cx), rt.step * 0.5 + 1e-3);
          ASSERT_LE(std::abs(maps->row.at<float>(y, x) - cy), rt.step * 0.5 + 1e-3);
        }
      }
  }
}

INSTANTIATE_TEST_SUITE_P(
    SizesStepsFamilies, RoundTripTest,
    testing::Values(RoundTrip{1024, 768, 1, CodeFamily::kGray, false, "opencv"},
                    RoundTrip{1024, 768, 1, CodeFamily::kBinary, false, "refs-pairs"},
                    RoundTrip{800, 600, 3, CodeFamily::kGray, true, "refs-plain"},
                    RoundTrip{800, 600, 3, CodeFamily::kBinary, true, "opencv"},
                    RoundTrip{1920, 1080, 2, CodeFamily::kGray, false, "refs-pairs"},
                    RoundTrip{333, 17, 1, CodeFamily::kBinary, false, "cols:split,rows:split"},
                    RoundTrip{64, 64, 64, CodeFamily::kGray, false, "white,black,cols,rows"},
                    RoundTrip{7, 5, 1, CodeFamily::kGray, true, "cols,rows"}));

}  // namespace
}  // namespace procam::vision
