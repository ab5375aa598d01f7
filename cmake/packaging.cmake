# CPack: `cpack -G DEB` (run in a build folder) makes odraz_VERSION_ARCH.deb
# of everything `cmake --install` lays out (bin/odraz, lib/, include/,
# share/odraz). Its run-time dependencies come from dpkg-shlibdeps (the
# shared libraries the executables link: Embree, OpenImageIO, TBB, Ceres, ...),
# plus Debian's python3-matplotlib for the PNG plots.
set(CPACK_PACKAGE_NAME odraz)
set(CPACK_PACKAGE_VENDOR "the odraz developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "odraz developers <odraz@invalid>")
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3, python3-matplotlib, libglm-dev")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "odraz renders glTF 2.0 scenes to OpenEXR and checks reflection models\n (reciprocity, energy conservation, sampling). The package holds the odraz\n command line, its scenes, plot scripts and docs, the header-only BSDF\n library and its CMake package.")
set(CPACK_GENERATOR DEB)
include(CPack)
