#pragma once
// WIDTHxHEIGHT options ("--proj 1024x768", "--eye-size 160x120") as value parsers for
// ArgParser::option, read by vision::parseSize so every program accepts the same text.
#include <string>

#include <opencv2/core/types.hpp>

#include "firmware_host/cli/numbers.hpp"

namespace procam::cli {

// Any positive size; the refusal is vision::parseSize's ("expected WIDTHxHEIGHT in pixels, e.g.
// 1024x768").
ValueParser<cv::Size> pixelSize();
// Width and height each in [lo, hi]; any refusal reads "--opt 'text': expected <expected>".
ValueParser<cv::Size> pixelSize(int lo, int hi, std::string expected);

}  // namespace procam::cli
