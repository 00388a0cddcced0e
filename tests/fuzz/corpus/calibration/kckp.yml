%YAML:1.0
---
Kc: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1400.0, 0., 640, 0., 1400.0, 512, 0., 0., 1. ]
kc: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.1, 0.02, 0.001, -0.002, 0. ]
Kp: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 2100.0, 0., 512, 0., 2100.0, 384, 0., 0., 1. ]
kp: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.1, 0.02, 0.001, -0.002, 0. ]
Rp: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 0.9998, 0., 0.0199987, 0., 1., 0., -0.0199987, 0., 0.9998 ]
Tp: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -150., 2., 10. ]
frameWidth: 1280
frameHeight: 1024
screenResX: 1024
screenResY: 768
cam_error: 0.2
proj_error: 0.4
stereo_error: 0.35
