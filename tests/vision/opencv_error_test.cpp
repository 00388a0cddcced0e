// OpenCV's exceptions in procam's words (vision/opencv_error.hpp): the function that refused and
// the kind of refusal, never OpenCV's own condition text.
#include "vision/opencv_error.hpp"

#include <gtest/gtest.h>

#include <string>

#include <opencv2/imgproc.hpp>

namespace procam::vision {
namespace {

TEST(OpenCvError, NamesTheFunctionAndTheKindNotOpenCvsText) {
  const cv::Exception assert_failed(cv::Error::StsAssert, "blockSize % 2 == 1",
                                    "void cv::boxFilter(cv::InputArray, ...)", "box_filter.cpp",
                                    12);
  EXPECT_EQ(openCvRefusal(assert_failed),
            "OpenCV's boxFilter refused it (an input outside what it accepts)");
  const cv::Exception sizes(cv::Error::StsUnmatchedSizes, "a.size == b.size", "cv::add", "f", 1);
  EXPECT_EQ(openCvRefusal(sizes),
            "OpenCV's add refused it (sizes that do not match or are out of range)");
  EXPECT_EQ(openCvRefusal(cv::Exception(cv::Error::StsNoMem, "x", "", "f", 1)),
            "OpenCV refused it (out of memory)");
}

TEST(OpenCvError, ARealRefusalIsTranslated) {
  cv::Mat img(8, 8, CV_8UC1, cv::Scalar(0)), out;
  try {
    cv::adaptiveThreshold(img, out, 255, cv::ADAPTIVE_THRESH_MEAN_C, cv::THRESH_BINARY, 4, 0);
    FAIL() << "an even block size was accepted";
  } catch (const cv::Exception& e) {
    const std::string m = openCvRefusal(e);
    EXPECT_EQ(m.find("blockSize"), std::string::npos) << m;
    EXPECT_NE(m.find("adaptiveThreshold"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace procam::vision
