# tools/: host programs (benchmarks, grid-fit, viewers).
add_subdirectory(avr-cycles)
add_subdirectory(bench-frontier)
add_subdirectory(bench-host)
add_subdirectory(fault-table)
