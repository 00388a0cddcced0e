#include "vision/opencv_error.hpp"

namespace procam::vision {
namespace {

const char* kindOf(int code) {
  switch (code) {
    case cv::Error::StsNoMem:
      return "out of memory";
    case cv::Error::StsBadSize:
    case cv::Error::StsUnmatchedSizes:
      return "sizes that do not match or are out of range";
    case cv::Error::StsUnsupportedFormat:
    case cv::Error::StsUnmatchedFormats:
    case cv::Error::BadDepth:
    case cv::Error::BadNumChannels:
      return "an image or matrix type it does not take";
    case cv::Error::StsOutOfRange:
    case cv::Error::StsBadArg:
      return "a value out of its range";
    case cv::Error::StsNullPtr:
    case cv::Error::StsBadPoint:
      return "an empty input";
    case cv::Error::StsParseError:
      return "a file it cannot parse";
    case cv::Error::StsNoConv:
      return "no convergence";
    case cv::Error::StsAssert:
      return "an input outside what it accepts";
    default:
      return "an input it cannot use";
  }
}

}  // namespace

std::string openCvRefusal(const cv::Exception& e) {
  if (e.func.empty()) return std::string("OpenCV refused it (") + kindOf(e.code) + ")";
  std::string func = e.func;
  // "cv::calibrateCamera" and "void cv::foo(...)" alike become "calibrateCamera"/"foo".
  if (const auto paren = func.find('('); paren != std::string::npos) func.resize(paren);
  if (const auto space = func.rfind(' '); space != std::string::npos) func.erase(0, space + 1);
  if (const auto colons = func.rfind("::"); colons != std::string::npos) func.erase(0, colons + 2);
  return "OpenCV's " + func + " refused it (" + kindOf(e.code) + ")";
}

}  // namespace procam::vision
