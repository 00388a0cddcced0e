%YAML:1.0
---
# A key-less entry in a flow map: OpenCV 4.6 makes a string of negative length of it
# (std::length_error), found by fuzz_calibration.
m: { a: 1, : d }
