# The vectorised 8-bit decoder (vision/decode_simd.hpp, decode_fused.cpp) against a per-pixel
# reference and the true stripes.
procam_add_test(NAME vision_decode_vector_test LABEL unit
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/decode_vector_test.cpp LIBS procam_vision)
