# Benchmarks: built with the tests, run by hand (they print tables; no test
# asserts a wall-clock time). Each module's benchmark adds its target below.
