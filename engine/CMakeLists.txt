# The engine is one library per concept folder (engine/src/<module>), combined into quadmc::engine.
# Each module lists the modules it may use; sources are picked up per folder.

configure_file(${CMAKE_CURRENT_SOURCE_DIR}/version.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/quadmc/version.hpp @ONLY)

function(quadmc_module name)
  cmake_parse_arguments(M "" "" "DEPS;LIBS" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${name}/*.cpp)
  if(srcs)
    add_library(quadmc_${name} STATIC ${srcs})
    set(scope PUBLIC)
  else()
    add_library(quadmc_${name} INTERFACE)
    set(scope INTERFACE)
  endif()
  add_library(quadmc::${name} ALIAS quadmc_${name})
  target_include_directories(quadmc_${name} ${scope} ${CMAKE_CURRENT_SOURCE_DIR}/include
                             ${CMAKE_CURRENT_BINARY_DIR}/generated)
  target_link_libraries(quadmc_${name} ${scope} ${M_DEPS} ${M_LIBS})
  if(srcs)
    target_link_libraries(quadmc_${name} PRIVATE quadmc_options)
    target_compile_features(quadmc_${name} PUBLIC cxx_std_20)
  endif()
endfunction()

# Dependency order: random <- config <- model <- control <- flight <- study <- io <- runner <- mpi
quadmc_module(random LIBS)
target_include_directories(quadmc_random SYSTEM INTERFACE ${RANDOM123_INCLUDE_DIR})
quadmc_module(config DEPS quadmc::random LIBS nlohmann_json::nlohmann_json Eigen3::Eigen)
quadmc_module(model DEPS quadmc::config)
# The model's lanes (src/model/lanes/kernel.inl: the right-hand side, its step and the Dryden
# filter) once per instruction set, chosen at run time (docs/architecture.md). No -mfma:
# -ffp-contract=off (quadmc_options) keeps every product and sum separately rounded, so every
# width computes the same bits.
set_source_files_properties(src/model/lanes/kernel_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
set_source_files_properties(src/model/lanes/kernel_avx512.cpp PROPERTIES COMPILE_OPTIONS
                            "-mavx512f;-mprefer-vector-width=512")
quadmc_module(control DEPS quadmc::model)
quadmc_module(flight DEPS quadmc::control)
quadmc_module(study DEPS quadmc::flight)
quadmc_module(io DEPS quadmc::study LIBS HDF5::HDF5)
quadmc_module(runner DEPS quadmc::io LIBS TBB::tbb)
# The metrics' lanes (src/runner/metric_lanes.inl) once per instruction set, as the kernel.
set_source_files_properties(src/runner/metric_lanes_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
set_source_files_properties(src/runner/metric_lanes_avx512.cpp PROPERTIES COMPILE_OPTIONS
                            "-mavx512f;-mprefer-vector-width=512")

add_library(quadmc_engine INTERFACE)
add_library(quadmc::engine ALIAS quadmc_engine)
target_link_libraries(quadmc_engine INTERFACE quadmc::runner)

# `quadmc run` under mpirun/srun (docs/cluster.md): a module of its own, so the build without
# MPI is the single-machine engine unchanged.
if(QUADMC_MPI)
  quadmc_module(mpi DEPS quadmc::runner LIBS MPI::MPI_CXX)
  target_compile_definitions(quadmc_mpi PUBLIC QUADMC_WITH_MPI=1)
  target_link_libraries(quadmc_engine INTERFACE quadmc::mpi)
endif()

file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
add_executable(quadmc ${app_srcs})
target_link_libraries(quadmc PRIVATE quadmc::engine CLI11::CLI11 quadmc_options)
set_target_properties(quadmc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
