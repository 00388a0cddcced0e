%YAML:1.0
---
# A matrix that claims 65536 x 32768 doubles and holds nine: OpenCV 4.6 allocated the 16 GiB
# its header claims before counting the data (found by fuzz_calibration).
camera_matrix: !!opencv-matrix
   rows: 65536
   cols: 32768
   dt: d
   data: [ 1000., 0., 512., 0., 1000., 384., 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
image_width: 1024
image_height: 768
