<?xml version="1.0"?>
<opencv_storage>
<img_shape type_id="opencv-matrix">
  <rows>2</rows>
  <cols>1</cols>
  <dt>d</dt>
  <data>
    1024. 1280.</data></img_shape>
<rms>0.857</rms>
<cam_int type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    1400.0  0.  640  0.  1400.0  512  0.  0.  1.</data></cam_int>
<cam_dist type_id="opencv-matrix">
  <rows>1</rows>
  <cols>5</cols>
  <dt>d</dt>
  <data>
    -0.1  0.02  0.001  -0.002  0.</data></cam_dist>
<proj_int type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    2100.0  0.  512  0.  2100.0  384  0.  0.  1.</data></proj_int>
<proj_dist type_id="opencv-matrix">
  <rows>1</rows>
  <cols>5</cols>
  <dt>d</dt>
  <data>
    -0.1  0.02  0.001  -0.002  0.</data></proj_dist>
<roration type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    0.9998  0.  0.0199987  0.  1.  0.  -0.0199987  0.  0.9998</data></roration>
<translation type_id="opencv-matrix">
  <rows>3</rows>
  <cols>1</cols>
  <dt>d</dt>
  <data>
    -150. 2. 10.</data></translation>
</opencv_storage>
