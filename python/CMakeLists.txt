# The Python module `granseg`: a package of Python files (read_run and friends) and the
# compiled extension granseg._core (pybind11, from Debian's archive) over libgranseg. It
# is built for Debian's python3 (/usr/bin/python3) when that is there, and laid out in
# build/python/ so that PYTHONPATH=build/python imports it from the build tree.
if(EXISTS /usr/bin/python3 AND NOT Python_EXECUTABLE)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG QUIET)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "granseg: no Python module (needs python3-dev and pybind11-dev)")
  return()
endif()
set(GRANSEG_PY_DIR ${CMAKE_BINARY_DIR}/python/granseg)
pybind11_add_module(granseg_python MODULE bindings.cpp)
target_link_libraries(granseg_python PRIVATE granseg_library)
# Where Debian's python3 finds packages under a prefix: lib/python3/dist-packages; the
# module finds libgranseg from there.
set(GRANSEG_PYTHON_INSTALL_DIR lib/python3/dist-packages/granseg CACHE INTERNAL "")
file(RELATIVE_PATH to_lib /prefix/${GRANSEG_PYTHON_INSTALL_DIR} /prefix/${CMAKE_INSTALL_LIBDIR})
set_target_properties(granseg_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${GRANSEG_PY_DIR}
                      BUILD_RPATH ${GRANSEG_LIB_DIR} INSTALL_RPATH "$ORIGIN/${to_lib}")
file(GLOB GRANSEG_PY_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/granseg/*.py)
foreach(f IN LISTS GRANSEG_PY_FILES)
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${GRANSEG_PY_DIR}/${name} COPYONLY)
endforeach()
install(TARGETS granseg_python LIBRARY DESTINATION ${GRANSEG_PYTHON_INSTALL_DIR} COMPONENT runtime)
install(FILES ${GRANSEG_PY_FILES} DESTINATION ${GRANSEG_PYTHON_INSTALL_DIR} COMPONENT runtime)
set(GRANSEG_PYTHON_BUILT ON PARENT_SCOPE)
set(GRANSEG_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)
