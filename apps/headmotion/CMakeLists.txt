# The CLI: one file per subcommand, each registering itself with the command table.
file(GLOB HEADMOTION_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(headmotion_cli ${HEADMOTION_CLI_SOURCES})
set_target_properties(headmotion_cli PROPERTIES OUTPUT_NAME headmotion)
target_compile_options(headmotion_cli PRIVATE ${HEADMOTION_WARNINGS})
target_compile_definitions(headmotion_cli PRIVATE HEADMOTION_VERSION="${PROJECT_VERSION}")
headmotion_unity(headmotion_cli)
target_link_libraries(headmotion_cli PRIVATE headmotion::headmotion CLI11::CLI11 Threads::Threads)
headmotion_system_library(headmotion_cli PORTAUDIO SONAME)
# Every command file includes CLI11 (header-only, about half of each file's compile time) and
# most of them Eigen through the motion headers: parsed once for all of them.
if(HEADMOTION_PCH)
  target_precompile_headers(headmotion_cli PRIVATE ${HEADMOTION_PCH_STD} <CLI/CLI.hpp>
                            <Eigen/Geometry> <nlohmann/json.hpp>)
endif()

include(GNUInstallDirs)

# The manual page and the bash completion script, written by the CLI from its own option
# definitions (cmd_generate.cc) and installed with it.
set(HEADMOTION_MAN_PAGE "${CMAKE_CURRENT_BINARY_DIR}/headmotion.1")
set(HEADMOTION_BASH_COMPLETION "${CMAKE_CURRENT_BINARY_DIR}/completion/headmotion")
add_custom_command(
  OUTPUT "${HEADMOTION_MAN_PAGE}" "${HEADMOTION_BASH_COMPLETION}"
  COMMAND ${CMAKE_COMMAND} -E make_directory "${CMAKE_CURRENT_BINARY_DIR}/completion"
  COMMAND headmotion_cli generate man > "${HEADMOTION_MAN_PAGE}"
  COMMAND headmotion_cli generate bash-completion > "${HEADMOTION_BASH_COMPLETION}"
  DEPENDS headmotion_cli
  COMMENT "Writing the headmotion manual page and bash completion"
  VERBATIM)
add_custom_target(headmotion_manual ALL DEPENDS "${HEADMOTION_MAN_PAGE}" "${HEADMOTION_BASH_COMPLETION}")
install(FILES "${HEADMOTION_MAN_PAGE}" DESTINATION "${CMAKE_INSTALL_MANDIR}/man1")
install(FILES "${HEADMOTION_BASH_COMPLETION}"
        DESTINATION "${CMAKE_INSTALL_DATADIR}/bash-completion/completions")

# The built-in default database, built from the shared corpus beside the binary, where
# `headmotion synth` and `headmotion db info` find it without --db (database/database.h,
# FindDefaultDatabase).
option(HEADMOTION_DEFAULT_DB "Build the default motion database from the corpus manifest" ON)
set(HEADMOTION_CORPUS_MANIFEST "${HEADMOTION_SHARED_DIR}/corpus/manifest.json" CACHE FILEPATH
    "Corpus manifest the default motion database is built from")
set(HEADMOTION_DEFAULT_DB_FILE "${CMAKE_CURRENT_BINARY_DIR}/default.hmdb" CACHE INTERNAL
    "The default motion database in the build tree")
if(HEADMOTION_DEFAULT_DB AND NOT EXISTS "${HEADMOTION_CORPUS_MANIFEST}")
  message(WARNING
    "headmotion: the default motion database is not built: the corpus manifest "
    "${HEADMOTION_CORPUS_MANIFEST} does not exist.\n"
    "It is the paired speech and head-motion corpus of the headmotion reference data (a folder "
    "'shared' beside the source tree, with corpus/manifest.json and the take files it lists). "
    "Put that folder there, or point the build at any corpus manifest with "
    "-DHEADMOTION_CORPUS_MANIFEST=/path/to/manifest.json (or -DHEADMOTION_SHARED_DIR=/path/to/shared), "
    "or turn the database off with -DHEADMOTION_DEFAULT_DB=OFF and pass --db to headmotion synth.")
elseif(HEADMOTION_DEFAULT_DB)
  add_custom_command(
    OUTPUT "${HEADMOTION_DEFAULT_DB_FILE}"
    COMMAND headmotion_cli db build "${HEADMOTION_CORPUS_MANIFEST}"
            -o "${HEADMOTION_DEFAULT_DB_FILE}" --quiet
    DEPENDS headmotion_cli "${HEADMOTION_CORPUS_MANIFEST}"
    COMMENT "Building the default motion database from ${HEADMOTION_CORPUS_MANIFEST}"
    VERBATIM)
  add_custom_target(headmotion_default_db ALL DEPENDS "${HEADMOTION_DEFAULT_DB_FILE}")
  install(FILES "${HEADMOTION_DEFAULT_DB_FILE}" DESTINATION "${CMAKE_INSTALL_DATADIR}/headmotion")
endif()

# What `make demo` needs and nothing more: the CLI and the default database it synthesises
# with (no tests, no benchmarks). `cmake --build --preset release --target headmotion_demo`.
add_custom_target(headmotion_demo)
add_dependencies(headmotion_demo headmotion_cli)
if(TARGET headmotion_default_db)
  add_dependencies(headmotion_demo headmotion_default_db)
endif()
