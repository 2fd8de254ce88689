# tools/: host programs (benchmarks, grid-fit, viewers).
