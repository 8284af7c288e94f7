# `cmake --install`: the executable, the library (with its builds for higher x86-64 levels
# in lib/glibc-hwcaps/), the public header, the CMake package (find_package(granseg)), the
# plotting scripts, the page of `granseg view` (share/granseg/view), and the Python module (python/CMakeLists.txt); `cpack -G DEB` packs
# the same tree.
include(CMakePackageConfigHelpers)

install(TARGETS granseg RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
install(TARGETS granseg_library EXPORT gransegTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT runtime
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
foreach(lib IN LISTS GRANSEG_HWCAPS_LIBS)
  get_target_property(dir ${lib} LIBRARY_OUTPUT_DIRECTORY)
  get_filename_component(level ${dir} NAME)
  install(TARGETS ${lib} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/glibc-hwcaps/${level} COMPONENT runtime)
endforeach()
install(DIRECTORY ${CMAKE_SOURCE_DIR}/include/granseg DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT runtime)
install(FILES ${CMAKE_SOURCE_DIR}/scripts/granseg_plot.py ${CMAKE_SOURCE_DIR}/scripts/paper_figures.py
              ${CMAKE_SOURCE_DIR}/scripts/sweep_plot.py ${CMAKE_SOURCE_DIR}/scripts/paraview_state.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/granseg/scripts COMPONENT runtime)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/share/view/ DESTINATION ${CMAKE_INSTALL_DATADIR}/granseg/view COMPONENT runtime)
install(FILES ${CMAKE_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime
        FILES_MATCHING PATTERN "*.md" PATTERN figures EXCLUDE)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/examples/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples COMPONENT runtime)

set(GRANSEG_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/granseg)
install(EXPORT gransegTargets NAMESPACE granseg:: DESTINATION ${GRANSEG_CMAKE_DIR} COMPONENT runtime)
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/gransegConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/gransegConfig.cmake INSTALL_DESTINATION ${GRANSEG_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/gransegConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/gransegConfig.cmake ${CMAKE_BINARY_DIR}/gransegConfigVersion.cmake
        DESTINATION ${GRANSEG_CMAKE_DIR} COMPONENT runtime)

# The .deb: its library dependencies from dpkg-shlibdeps, the programs the commands call.
set(CPACK_PACKAGE_NAME granseg)
set(CPACK_PACKAGE_VENDOR "granseg")
set(CPACK_PACKAGE_CONTACT "granseg developers <granseg@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "simulator of vibrated granular layers on a sawtooth base")
set(CPACK_PACKAGE_DESCRIPTION "granseg simulates the segregation of a bidisperse granular layer on a vibrated sawtooth base (Rapaport's model), in 2D and 3D, with a command line, a C++ library and a Python module.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3 (>= 3.11), python3 (<< 3.12), python3-numpy, python3-matplotlib")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3-pandas, povray, ffmpeg, openmpi-bin")
set(CPACK_GENERATOR DEB)
set(CPACK_STRIP_FILES ON)
include(CPack)
