# Benchmarks (not tests): `quadmc_bench` times the paper scenario end to end and a minimal
# hand-written loop of the same equations. Results: docs/performance.md.
add_executable(quadmc_bench bench_flight.cpp hand_loop.cpp)
target_link_libraries(quadmc_bench PRIVATE quadmc::engine quadmc_options)
set_target_properties(quadmc_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# The writer's ceiling (rows/s into the partial file): docs/cluster.md.
add_executable(quadmc_bench_writer bench_writer.cpp)
target_link_libraries(quadmc_bench_writer PRIVATE quadmc::engine quadmc_options)
set_target_properties(quadmc_bench_writer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# run_batch's cost per block beyond the flights (an MPI worker's turnaround): docs/cluster.md.
add_executable(quadmc_bench_batch bench_batch.cpp)
target_link_libraries(quadmc_bench_batch PRIVATE quadmc::engine quadmc_options)
set_target_properties(quadmc_bench_batch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# model::pow against glibc's pow at each lane width the kernels use: docs/performance.md.
add_executable(quadmc_bench_pow bench_pow.cpp)
target_link_libraries(quadmc_bench_pow PRIVATE quadmc::engine quadmc_options)
set_target_properties(quadmc_bench_pow PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
