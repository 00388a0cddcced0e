# The unit's extra seated threads (unit::SeatedLane): order, drain, and on the charged clock a
# core of their own whose results are visible from their end in unit time.
procam_add_test(NAME seated_lane_test LABEL sim
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/seated_lane_test.cpp LIBS procam_unit)
