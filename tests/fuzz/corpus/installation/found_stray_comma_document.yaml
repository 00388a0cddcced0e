# Bad unit file: a document that starts with ',' (yaml-cpp 0.7 made empty documents of it
# forever, filling memory; found by fuzz_unit).
# expect: 6 | YAML syntax | well-formed YAML
name: bad
---
, x
