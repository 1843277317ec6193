# The Python module (docs/python.md): quadmc._core (pybind11, the C++ in src/) and the pure-Python
# package quadmc (quadmc/), laid out with the report package quadmc_report in
# ${PROJECT_BINARY_DIR}/python, so that PYTHONPATH=build/<preset>/python imports it. `cmake
# --install` puts the same layout under ${CMAKE_INSTALL_PREFIX}/${QUADMC_PYTHON_INSTALL_DIR}.
set(QUADMC_PYTHON_INSTALL_DIR "python" CACHE STRING "Where cmake --install puts quadmc (under the prefix)")
set(out ${PROJECT_BINARY_DIR}/python)

file(GLOB core_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(quadmc_python MODULE ${core_srcs})
# The engine's own libraries (not quadmc::engine: MPI stays out of the module).
target_link_libraries(quadmc_python PRIVATE quadmc::runner quadmc_options)
set_target_properties(quadmc_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${out}/quadmc)

# The pure-Python files, copied beside the compiled module.
file(GLOB package_files CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     ${CMAKE_CURRENT_SOURCE_DIR}/quadmc/*.py)
file(GLOB report_files CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/scripts
     ${PROJECT_SOURCE_DIR}/scripts/quadmc_report/*.py)
set(copied)
foreach(f IN LISTS package_files)
  add_custom_command(OUTPUT ${out}/${f} DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${f}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/${f} ${out}/${f})
  list(APPEND copied ${out}/${f})
endforeach()
foreach(f IN LISTS report_files)
  add_custom_command(OUTPUT ${out}/${f} DEPENDS ${PROJECT_SOURCE_DIR}/scripts/${f}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${PROJECT_SOURCE_DIR}/scripts/${f} ${out}/${f})
  list(APPEND copied ${out}/${f})
endforeach()
add_custom_target(quadmc_python_files ALL DEPENDS ${copied})
add_dependencies(quadmc_python quadmc_python_files)

install(TARGETS quadmc_python LIBRARY DESTINATION ${QUADMC_PYTHON_INSTALL_DIR}/quadmc)
install(DIRECTORY ${out}/quadmc ${out}/quadmc_report DESTINATION ${QUADMC_PYTHON_INSTALL_DIR}
        FILES_MATCHING PATTERN "*.py")
