# Coverage-guided fuzzing of the study parser and validator (QUADMC_FUZZ, clang only): every
# project target is instrumented (quadmc_options, top-level CMakeLists.txt), this executable links
# libFuzzer. Build it in its own tree with the `fuzz` preset; run it with scripts/fuzz.
add_executable(fuzz_study study_fuzz.cpp)
target_link_libraries(fuzz_study PRIVATE quadmc::study quadmc_options)
target_link_options(fuzz_study PRIVATE -fsanitize=fuzzer)
set_target_properties(fuzz_study PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
