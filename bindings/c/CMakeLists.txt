# libheadmotion_c: the C API (include/headmotion/c/headmotion.h) over the static stage
# libraries, which CMAKE_POSITION_INDEPENDENT_CODE lets it contain. Only the hm_* symbols are
# exported (headmotion_c.map); the SONAME carries the ABI version of the header
# (HM_ABI_VERSION), the file name the release: libheadmotion_c.so.<abi>.<minor>.<patch>.
file(STRINGS ${PROJECT_SOURCE_DIR}/include/headmotion/c/headmotion.h abi_line
     REGEX "^#define HM_ABI_VERSION [0-9]+$")
string(REGEX REPLACE "^#define HM_ABI_VERSION ([0-9]+)$" "\\1" HEADMOTION_C_ABI "${abi_line}")
if(NOT HEADMOTION_C_ABI MATCHES "^[0-9]+$")
  message(FATAL_ERROR "headmotion: no HM_ABI_VERSION in include/headmotion/c/headmotion.h")
endif()

add_library(headmotion_c SHARED errors.cc database.cc motion.cc synthesis.cc pitch.cc)
add_library(headmotion::headmotion_c ALIAS headmotion_c)
target_include_directories(headmotion_c PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_options(headmotion_c PRIVATE ${HEADMOTION_WARNINGS})
target_compile_definitions(headmotion_c PRIVATE
    HEADMOTION_VERSION="${PROJECT_VERSION}"
    HEADMOTION_VERSION_MAJOR=${PROJECT_VERSION_MAJOR}
    HEADMOTION_VERSION_MINOR=${PROJECT_VERSION_MINOR}
    HEADMOTION_VERSION_PATCH=${PROJECT_VERSION_PATCH})
target_link_libraries(headmotion_c PRIVATE headmotion_bindings)
set(version_script ${CMAKE_CURRENT_SOURCE_DIR}/headmotion_c.map)
target_link_options(headmotion_c PRIVATE "LINKER:--version-script=${version_script}")
if(NOT HEADMOTION_SANITIZE AND NOT HEADMOTION_FUZZ)
  # Every symbol resolved at link time (the sanitizer runtimes come with the executable).
  target_link_options(headmotion_c PRIVATE "LINKER:--no-undefined")
endif()
set_target_properties(headmotion_c PROPERTIES
    VERSION ${HEADMOTION_C_ABI}.${PROJECT_VERSION_MINOR}.${PROJECT_VERSION_PATCH}
    SOVERSION ${HEADMOTION_C_ABI}
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    LINK_DEPENDS ${version_script}
    EXPORT_NAME headmotion_c)

# The built-in database beside the library, where hm_database_open_default looks first (the
# installed library finds it under ../share/headmotion).
if(TARGET headmotion_default_db)
  file(CREATE_LINK "${HEADMOTION_DEFAULT_DB_FILE}" "${CMAKE_CURRENT_BINARY_DIR}/default.hmdb"
       SYMBOLIC)
endif()

configure_file(headmotion-c.pc.in ${CMAKE_CURRENT_BINARY_DIR}/headmotion-c.pc @ONLY)
install(TARGETS headmotion_c EXPORT headmotionTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT c_api NAMELINK_COMPONENT c_api)
install(FILES ${PROJECT_SOURCE_DIR}/include/headmotion/c/headmotion.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/headmotion/c COMPONENT c_api)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/headmotion-c.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT c_api)
