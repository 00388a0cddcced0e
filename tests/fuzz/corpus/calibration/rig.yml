%YAML:1.0
---
# procam calibration: X_proj = R * X_cam + T (millimetres); RMS in pixels
camera:
   camera_matrix: !!opencv-matrix
      rows: 3
      cols: 3
      dt: d
      data: [ 1400.0, 0., 640.0, 0., 1400.0, 512.0, 0., 0., 1. ]
   distortion_coefficients: !!opencv-matrix
      rows: 1
      cols: 5
      dt: d
      data: [ -0.1, 0.02, 0.001, -0.002, 0. ]
   image_width: 1280
   image_height: 1024
   rms: 0.2987
projector:
   camera_matrix: !!opencv-matrix
      rows: 3
      cols: 3
      dt: d
      data: [ 2100.0, 0., 512.0, 0., 2100.0, 384.0, 0., 0., 1. ]
   distortion_coefficients: !!opencv-matrix
      rows: 1
      cols: 5
      dt: d
      data: [ -0.1, 0.02, 0.001, -0.002, 0. ]
   image_width: 1024
   image_height: 768
   rms: 0.2987
R: !!opencv-matrix
      rows: 3
      cols: 3
      dt: d
      data: [ 0.9998, 0., 0.0199987, 0., 1., 0., -0.0199987, 0., 0.9998 ]
T: !!opencv-matrix
      rows: 3
      cols: 1
      dt: d
      data: [ -150., 2., 10. ]
rms: 0.2623
