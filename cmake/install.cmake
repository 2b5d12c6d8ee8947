# Installation: `cmake --install build --prefix P` puts the CLI (and its learned-methods plugin,
# next to it, where it looks), the segmenting libraries, their headers and a CMake package
# (P/lib/cmake/trussseg: find_package(trussseg CONFIG), targets trussseg::core, io, config,
# method). Component `dev` alone (--component dev) installs the libraries, headers and package.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(TRUSSSEG_EXPORTED trussseg_core trussseg_io trussseg_config trussseg_method trussseg_plugin_loader)
set_target_properties(trussseg_core PROPERTIES EXPORT_NAME core)
set_target_properties(trussseg_io PROPERTIES EXPORT_NAME io)
set_target_properties(trussseg_config PROPERTIES EXPORT_NAME config)
set_target_properties(trussseg_method PROPERTIES EXPORT_NAME method)
set_target_properties(trussseg_plugin_loader PROPERTIES EXPORT_NAME plugin_loader)
target_include_directories(trussseg_core PUBLIC $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
install(TARGETS ${TRUSSSEG_EXPORTED} EXPORT trussseg-targets COMPONENT dev
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/trussseg ${CMAKE_BINARY_DIR}/include/trussseg DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        COMPONENT dev FILES_MATCHING PATTERN "*.hpp")
install(EXPORT trussseg-targets NAMESPACE trussseg:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/trussseg COMPONENT dev)
configure_package_config_file(cmake/trussseg-config.cmake.in ${CMAKE_BINARY_DIR}/trussseg-config.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/trussseg)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/trussseg-config-version.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/trussseg-config.cmake ${CMAKE_BINARY_DIR}/trussseg-config-version.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/trussseg COMPONENT dev)
# Installed programs keep the run paths of their libraries (libtorch lies outside the system's).
set_target_properties(trussseg PROPERTIES INSTALL_RPATH_USE_LINK_PATH TRUE)
install(TARGETS trussseg RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT cli)
if(TARGET trussseg_learn_plugin)
  set_target_properties(trussseg_learn_plugin PROPERTIES INSTALL_RPATH_USE_LINK_PATH TRUE)
  install(TARGETS trussseg_learn_plugin LIBRARY DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT cli)
endif()

# A Debian package of both components (`cpack -G DEB` in the build directory; install.deb tests it):
# prefix /usr, dependencies from the programs' shared libraries (dpkg-shlibdeps).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME trussseg)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_CONTACT "trussseg <trussseg@example.org>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
include(CPack)
