# install(EXPORT) with a package config, so other projects can
#   find_package(headmotion) and link headmotion::headmotion.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The C API's header is installed with its library (bindings/c, component c_api).
install(DIRECTORY include/headmotion DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        PATTERN "c" EXCLUDE)
install(TARGETS ${HEADMOTION_ALL_MODULES} headmotion EXPORT headmotionTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS headmotion_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The video importer's face tracker, found beside the installed CLI (src/motion/formats/video):
# the script, its pinned package list and the npm packages `make facemesh-deps` installed.
set(HEADMOTION_FACEMESH_DESTINATION ${CMAKE_INSTALL_DATADIR}/headmotion/facemesh)
install(FILES facemesh/track.mjs facemesh/package.json facemesh/package-lock.json
        DESTINATION ${HEADMOTION_FACEMESH_DESTINATION})
install(DIRECTORY facemesh/node_modules DESTINATION ${HEADMOTION_FACEMESH_DESTINATION} OPTIONAL)
install(EXPORT headmotionTargets NAMESPACE headmotion::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/headmotion)
configure_package_config_file(cmake/headmotionConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/headmotionConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/headmotion)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/headmotionConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/headmotionConfig.cmake
        ${CMAKE_CURRENT_BINARY_DIR}/headmotionConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/headmotion)
