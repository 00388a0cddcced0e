#pragma once
// OpenCV's exceptions in procam's words. Its text ("blockSize % 2 == 1", "readRawData can only
// be used ...") names its own variables and source lines, which a user cannot act on; what is
// kept is which function refused and the kind of refusal, and the caller says what it was doing
// and what it expected.
#include <string>

#include <opencv2/core.hpp>

namespace procam::vision {

// "OpenCV's calibrateCamera refused it (sizes that do not match)".
std::string openCvRefusal(const cv::Exception& e);

}  // namespace procam::vision
