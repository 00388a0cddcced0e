<?xml version="1.0"?>
<opencv_storage>
<frames>
  "cols:pairs" "rows:pairs" white black</frames>
<codes>gray</codes>
<axes>"cols,rows"</axes>
<proj_width>1024</proj_width>
<proj_height>768</proj_height>
<step>2</step>
</opencv_storage>
