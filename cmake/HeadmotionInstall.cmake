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
