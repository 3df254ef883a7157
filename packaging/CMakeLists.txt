# Installation layout and the Debian package (cpack -G DEB from the build folder).
include(GNUInstallDirs)
install(FILES rigtransfer.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
install(FILES rigtransfer-mime.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/mime/packages RENAME rigtransfer.xml)
install(FILES ${PROJECT_SOURCE_DIR}/resources/icons/rigtransfer.svg
        DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/resources/samples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/rigtransfer/samples)
install(FILES ${PROJECT_SOURCE_DIR}/tests/data/markers/m_naked_to_f_dress.json
              ${PROJECT_SOURCE_DIR}/tests/data/markers/m_naked_to_m_robe.json
              ${PROJECT_SOURCE_DIR}/tests/data/markers/m_naked_to_m_naked.json
        DESTINATION ${CMAKE_INSTALL_DATADIR}/rigtransfer/samples/markers)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/rigtransfer)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/rigtransfer)

# Man page: gzipped at build time, as Debian policy wants.
find_program(GZIP_EXECUTABLE gzip REQUIRED)
set(RT_MAN_GZ ${CMAKE_CURRENT_BINARY_DIR}/rigtransfer-cli.1.gz)
add_custom_command(OUTPUT ${RT_MAN_GZ}
  COMMAND ${GZIP_EXECUTABLE} -9 -n -c ${CMAKE_CURRENT_SOURCE_DIR}/rigtransfer-cli.1 > ${RT_MAN_GZ}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/rigtransfer-cli.1)
add_custom_target(rt_manpage ALL DEPENDS ${RT_MAN_GZ})
install(FILES ${RT_MAN_GZ} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)

set(CPACK_GENERATOR "DEB")
set(CPACK_PACKAGE_NAME "rigtransfer")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_VENDOR "RigTransfer")
set(CPACK_PACKAGE_CONTACT "RigTransfer developers <rigtransfer@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Transfer a character's skeleton, skin and animations to a static mesh")
set(CPACK_PACKAGE_FILE_NAME "rigtransfer_${PROJECT_VERSION}_amd64")
set(CPACK_DEBIAN_PACKAGE_SECTION "graphics")
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE "amd64")
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)   # runtime library dependencies from dpkg-shlibdeps
set(CPACK_DEBIAN_PACKAGE_DEPENDS "shared-mime-info, desktop-file-utils")
set(CPACK_STRIP_FILES ON)
include(CPack)
