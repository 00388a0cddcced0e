# The programs' log (firmware_host/logging/): the level from PROCAM_LOG_LEVEL, the line format on
# a terminal or pipe, the progress line, and the journal decision. No journald needed: nothing
# is sent to the journal.
procam_add_test(NAME logging_test LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/logging_test.cpp
  LIBS procam_logging)
