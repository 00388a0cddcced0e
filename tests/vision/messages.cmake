# Messages in procam's words: text from files made safe for a terminal
# (vision/printable_text.hpp), OpenCV's exceptions translated (vision/opencv_error.hpp).
procam_add_test(NAME vision_messages_test LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/printable_text_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/opencv_error_test.cpp
  LIBS procam_vision)
