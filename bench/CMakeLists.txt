# Benchmarks live beside their tests (label bench).
