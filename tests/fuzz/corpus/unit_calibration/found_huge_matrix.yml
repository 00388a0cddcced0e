%YAML:1.0
---
unit: default
cameras:
   -
      name: cam_left
      calibrated: 1
      image_width: 640
      image_height: 480
      camera_matrix: !!opencv-matrix { rows: 3, cols: 3, dt: d, data: [ 800.0, 0., 320.0, 0., 800.0, 240.0, 0., 0., 1. ] }
      distortion_coefficients: !!opencv-matrix { rows: 1, cols: 5, dt: d, data: [ -0.1, 0.02, 0.001, -0.002, 0. ] }
      rms: 1.08e-01
      R: !!opencv-matrix { rows: 65536, cols: 32768, dt: d, data: [ 0.9998, 0., 0.0199987, 0., 1., 0., -0.0199987, 0., 0.9998 ] }
      T: !!opencv-matrix { rows: 3, cols: 1, dt: d, data: [ 10., -20., 2500. ] }
   -
      name: cam_right
      calibrated: 1
      image_width: 640
      image_height: 480
      camera_matrix: !!opencv-matrix { rows: 3, cols: 3, dt: d, data: [ 810.0, 0., 320.0, 0., 810.0, 240.0, 0., 0., 1. ] }
      distortion_coefficients: !!opencv-matrix { rows: 1, cols: 5, dt: d, data: [ -0.1, 0.02, 0.001, -0.002, 0. ] }
      rms: 1.08e-01
      R: !!opencv-matrix { rows: 3, cols: 3, dt: d, data: [ 0.9998, 0., 0.0199987, 0., 1., 0., -0.0199987, 0., 0.9998 ] }
      T: !!opencv-matrix { rows: 3, cols: 1, dt: d, data: [ 10., -20., 2500. ] }
projectors:
   -
      name: wall_south
      calibrated: 0
      image_width: 800
      image_height: 600
   -
      name: wall_north
      calibrated: 1
      image_width: 1024
      image_height: 768
      camera_matrix: !!opencv-matrix { rows: 3, cols: 3, dt: d, data: [ 1500.0, 0., 512.0, 0., 1500.0, 384.0, 0., 0., 1. ] }
      distortion_coefficients: !!opencv-matrix { rows: 1, cols: 5, dt: d, data: [ -0.1, 0.02, 0.001, -0.002, 0. ] }
      rms: 1.08e-01
      R: !!opencv-matrix { rows: 3, cols: 3, dt: d, data: [ 0.9998, 0., 0.0199987, 0., 1., 0., -0.0199987, 0., 0.9998 ] }
      T: !!opencv-matrix { rows: 3, cols: 1, dt: d, data: [ 10., -20., 2500. ] }
