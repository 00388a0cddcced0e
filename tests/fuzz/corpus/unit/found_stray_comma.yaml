# A document that starts with ',': yaml-cpp 0.7 looped on it forever, filling memory (found by
# fuzz_unit). Units and installations share the reader.
, x
