cmake_minimum_required(VERSION 3.25)
project(quadmc VERSION 0.1.0 DESCRIPTION "Monte Carlo batch study engine for quadrotor flight dynamics"
        LANGUAGES C CXX)

option(QUADMC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(QUADMC_BUILD_BENCH "Build the benchmark programs in bench/" ON)
option(QUADMC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(QUADMC_NATIVE "Tune for this machine's CPU (-march=native); breaks bit-for-bit portability" OFF)
option(QUADMC_WERROR "Treat warnings as errors on project targets" ON)
# The right-hand side spans several modules; inlining across them is measured in
# docs/performance.md.
option(QUADMC_LTO "Link-time optimisation in Release and RelWithDebInfo builds" ON)
# libFuzzer target for the study parser (tests/fuzz, scripts/fuzz): clang only, its own build tree.
option(QUADMC_FUZZ "Build the coverage-guided fuzz target (clang, -fsanitize=fuzzer,address,undefined)" OFF)

set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Link-time optimisation for Release and RelWithDebInfo, not for the sanitizer build. It only
# inlines across translation units: with -ffp-contract=off it changes no computed value
# (checked: every metric of the studies/ files came out the same bit for bit).
if(QUADMC_LTO AND NOT QUADMC_SANITIZE AND NOT QUADMC_FUZZ)
  include(CheckIPOSupported)
  check_ipo_supported(RESULT quadmc_ipo_ok OUTPUT quadmc_ipo_why LANGUAGES CXX)
  if(quadmc_ipo_ok)
    set(CMAKE_INTERPROCEDURAL_OPTIMIZATION_RELEASE ON)
    set(CMAKE_INTERPROCEDURAL_OPTIMIZATION_RELWITHDEBINFO ON)
  else()
    message(STATUS "quadmc: link-time optimisation not supported here: ${quadmc_ipo_why}")
  endif()
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(CLI11 REQUIRED)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
# Scale-out over MPI (docs/cluster.md): on when an MPI library is found; off, the build is the
# single-machine engine. Off by default in the sanitizer build: Open MPI keeps allocations past
# MPI_Finalize (it ships /usr/share/openmpi/openmpi-valgrind.supp for them), which LeakSanitizer
# (scripts/test: detect_leaks=1) would report as failures of every mpirun test; the release
# build runs the MPI tests.
find_package(MPI COMPONENTS CXX)
set(quadmc_mpi_default ${MPI_CXX_FOUND})
if(QUADMC_SANITIZE)
  set(quadmc_mpi_default OFF)
endif()
option(QUADMC_MPI "Build `quadmc run` for MPI launchers (mpirun, srun)" ${quadmc_mpi_default})
if(QUADMC_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "QUADMC_MPI is ON but no MPI was found (Debian: openmpi-bin libopenmpi-dev)")
endif()
# The Python module `quadmc` (engine/python, docs/python.md): on when pybind11 and Python's
# development files are found. Debian's interpreter, /usr/bin/python3, is the one that sees the
# python3-* packages. Off in the sanitizer and fuzz builds: an ASan-instrumented module needs
# the sanitizer runtime preloaded into python3.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG QUIET)
set(quadmc_python_default OFF)
if(Python3_FOUND AND pybind11_FOUND AND NOT QUADMC_SANITIZE AND NOT QUADMC_FUZZ)
  set(quadmc_python_default ON)
endif()
option(QUADMC_BUILD_PYTHON "Build the Python module quadmc (pybind11)" ${quadmc_python_default})
if(QUADMC_BUILD_PYTHON)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "QUADMC_BUILD_PYTHON is ON but pybind11 was not found (Debian: pybind11-dev python3-dev)")
  endif()
  # The engine's static libraries go into the module (a shared object) too. No semantic
  # interposition: calls between the engine's own functions inline as in an executable.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

# Git commit for the results files' provenance (OpenMC-style self-describing output).
execute_process(COMMAND git rev-parse HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE QUADMC_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT QUADMC_GIT_COMMIT)
  set(QUADMC_GIT_COMMIT "unknown")
endif()

# Flags for project targets only (never global).
add_library(quadmc_options INTERFACE)
target_compile_features(quadmc_options INTERFACE cxx_std_20)
target_compile_options(quadmc_options INTERFACE -Wall -Wextra -Wpedantic
                       $<$<BOOL:${QUADMC_WERROR}>:-Werror>
                       # Bit-for-bit reproducibility: no FMA contraction, no fast-math.
                       -ffp-contract=off
                       # sqrt becomes one instruction instead of a call kept for errno; every
                       # value stays the same (IEEE sqrt is correctly rounded either way).
                       -fno-math-errno
                       $<$<BOOL:${QUADMC_BUILD_PYTHON}>:-fno-semantic-interposition>
                       $<$<BOOL:${QUADMC_NATIVE}>:-march=native>)
if(QUADMC_SANITIZE)
  target_compile_options(quadmc_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=all)
  target_link_options(quadmc_options INTERFACE -fsanitize=address,undefined)
endif()

if(QUADMC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "QUADMC_FUZZ needs clang (cmake --preset fuzz; scripts/fuzz)")
  endif()
  # Coverage instrumentation and sanitizers on every project target; fuzz_study links libFuzzer.
  target_compile_options(quadmc_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                         -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(quadmc_options INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(engine)
if(QUADMC_BUILD_PYTHON)
  add_subdirectory(engine/python)
endif()
if(QUADMC_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(QUADMC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(QUADMC_BUILD_BENCH AND EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
