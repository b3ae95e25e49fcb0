# The Blender add-on as the zip Blender installs (Edit > Preferences > Add-ons > Install...):
# build/<preset>/integrations/blender/headmotion_blender.zip, installed to
# share/headmotion/blender/. Made with CMake's own zip writer; nothing runs Blender here.
set(HEADMOTION_BLENDER_ADDON_ZIP "${CMAKE_CURRENT_BINARY_DIR}/headmotion_blender.zip"
    CACHE INTERNAL "The Blender add-on's zip")
file(GLOB HEADMOTION_BLENDER_ADDON_FILES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/headmotion_blender/*.py)
add_custom_command(
  OUTPUT "${HEADMOTION_BLENDER_ADDON_ZIP}"
  COMMAND ${CMAKE_COMMAND} -E tar cf "${HEADMOTION_BLENDER_ADDON_ZIP}" --format=zip
          headmotion_blender/__init__.py
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  DEPENDS ${HEADMOTION_BLENDER_ADDON_FILES}
  COMMENT "Packing the Blender add-on")
add_custom_target(headmotion_blender_addon ALL DEPENDS "${HEADMOTION_BLENDER_ADDON_ZIP}")
include(GNUInstallDirs)
install(FILES "${HEADMOTION_BLENDER_ADDON_ZIP}" DESTINATION "${CMAKE_INSTALL_DATADIR}/headmotion/blender")
