find_package(GTest REQUIRED)
include(GoogleTest)

# What tests share beyond the tolerances: the independent reference model (tests/support).
file(GLOB support_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(quadmc_test_support STATIC ${support_srcs})
target_include_directories(quadmc_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(quadmc_test_support PUBLIC quadmc::model PRIVATE quadmc_options)

# One test executable per folder under tests/engine (mirroring engine/src/<module>), so a module's
# tests build and link against that module only. Each test is labelled with its module
# (ctest -L model). (gtest_discover_tests cannot carry a list of labels.)
file(GLOB test_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/engine/*)
foreach(dir ${test_dirs})
  if(NOT IS_DIRECTORY ${dir})
    continue()
  endif()
  get_filename_component(module ${dir} NAME)
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${dir}/*_test.cpp)
  if(NOT srcs)
    continue()
  endif()
  if(NOT TARGET quadmc_${module})
    continue()  # a module this build leaves out (tests/engine/mpi without QUADMC_MPI)
  endif()
  set(target test_${module})
  add_executable(${target} ${srcs})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE quadmc::${module} quadmc_test_support GTest::gtest_main
                        GTest::gmock quadmc_options)
  target_compile_definitions(${target} PRIVATE
    QUADMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    QUADMC_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${module})
endforeach()

# The runner's end-to-end tests drive the real `quadmc` executable (kill-and-resume, threads,
# shards, rerun): build it first and pass its path.
if(TARGET test_runner)
  add_dependencies(test_runner quadmc)
  target_compile_definitions(test_runner PRIVATE QUADMC_CLI="$<TARGET_FILE:quadmc>")
endif()

# MPI end to end: `mpirun -n 2|3 quadmc run` against the single-machine file (labelled mpi).
if(TARGET test_mpi)
  add_dependencies(test_mpi quadmc)
  target_compile_definitions(test_mpi PRIVATE QUADMC_CLI="$<TARGET_FILE:quadmc>"
                             QUADMC_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()

# Every test executable and what they drive: `cmake --build <tree> --target quadmc_tests` builds
# what ctest and pytest run and nothing else (no benchmarks; scripts/test --quick): the CLI, and
# the Python module when it is built (tests/scripts/test_python_*.py import it, and compare its
# git commit with the CLI's).
add_custom_target(quadmc_tests)
add_dependencies(quadmc_tests quadmc)
if(TARGET quadmc_python)
  add_dependencies(quadmc_tests quadmc_python quadmc_python_files)
endif()
foreach(dir ${test_dirs})
  get_filename_component(module ${dir} NAME)
  if(TARGET test_${module})
    add_dependencies(quadmc_tests test_${module})
  endif()
endforeach()
