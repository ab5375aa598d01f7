cmake_minimum_required(VERSION 3.25)
project(odraz VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Physically based BRDF/BSDF lobes and an Embree path tracer for glTF 2.0")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(ODRAZ_BUILD_RENDERER "Build the renderer (needs Embree, OpenImageIO, tinygltf, TBB)" ON)
option(ODRAZ_BUILD_TESTS "Build the test suite" ON)
option(ODRAZ_BUILD_HEAVY_TESTS "Build the heavy sweeps (tests/*/heavy_*.cpp, label heavy)" ON)
option(ODRAZ_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
# MPI (Open MPI from Debian: libopenmpi-dev): `mpirun -n N odraz render`
# (src/mpi/, docs/distributed.md). On by default when CMake finds an MPI.
if(NOT DEFINED ODRAZ_WITH_MPI)
  find_package(MPI QUIET COMPONENTS CXX)
endif()
option(ODRAZ_WITH_MPI "Distributed rendering with MPI (mpirun -n N odraz render)" ${MPI_CXX_FOUND})
# Decoders of compressed glTF data (src/scene/gltf_draco.cpp, gltf_meshopt.cpp,
# gltf_webp.cpp), each from its Debian 12 package; ON by default, and a build
# without one (OFF) refuses files that require its extension, saying so.
option(ODRAZ_WITH_DRACO "KHR_draco_mesh_compression (libdraco-dev)" ON)
option(ODRAZ_WITH_MESHOPT "EXT_meshopt_compression (libmeshoptimizer-dev)" ON)
option(ODRAZ_WITH_WEBP "EXT_texture_webp (libwebp-dev)" ON)
option(ODRAZ_FUZZ "Build only the libFuzzer target of the glTF loader (clang; see fuzz/README.md)" OFF)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(glm REQUIRED)

# ---------------------------------------------------------------------------
# odraz::bsdf, the header-first lobe library: core math, sampling, spectra and
# the lobes. It depends on GLM only, so programs can use it alone.
add_library(odraz_bsdf INTERFACE)
add_library(odraz::bsdf ALIAS odraz_bsdf)
set_target_properties(odraz_bsdf PROPERTIES EXPORT_NAME bsdf)
target_include_directories(odraz_bsdf INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(odraz_bsdf INTERFACE cxx_std_20)
target_link_libraries(odraz_bsdf INTERFACE glm::glm)

# Warnings for our own code only.
add_library(odraz_warnings INTERFACE)
target_compile_options(odraz_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-missing-field-initializers)

if(ODRAZ_FUZZ)
  # A build of its own (instrumented scene code and tinygltf): nothing else.
  add_subdirectory(fuzz)
  return()
endif()

if(ODRAZ_BUILD_RENDERER)
  find_package(embree 3.13 REQUIRED)
  find_package(OpenImageIO REQUIRED)
  find_package(TinyGLTF REQUIRED)
  find_package(TBB REQUIRED)
  find_package(Threads REQUIRED)
  if(ODRAZ_WITH_MPI)
    find_package(MPI REQUIRED COMPONENTS CXX)
  endif()
  # Debian ships CMake packages for Draco (draco::draco) and meshoptimizer
  # (meshoptimizer::meshoptimizer), a pkg-config file for libwebp.
  if(ODRAZ_WITH_DRACO)
    find_package(draco REQUIRED)
  endif()
  if(ODRAZ_WITH_MESHOPT)
    find_package(meshoptimizer REQUIRED)
  endif()
  if(ODRAZ_WITH_WEBP)
    find_package(PkgConfig REQUIRED)
    pkg_check_modules(WEBP REQUIRED IMPORTED_TARGET libwebp)
  endif()
  # Debian's OpenImageIO target names /usr/include/opencv4 (an OpenCV it does
  # not need us to have): drop that path from the imported target.
  foreach(_oiio_target OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util)
    if(TARGET ${_oiio_target})
      get_target_property(_dirs ${_oiio_target} INTERFACE_INCLUDE_DIRECTORIES)
      if(_dirs)
        list(FILTER _dirs EXCLUDE REGEX "opencv4")
        set_target_properties(${_oiio_target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_dirs}")
      endif()
    endif()
  endforeach()
  add_subdirectory(src)
  add_subdirectory(apps)
endif()

if(ODRAZ_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(ODRAZ_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# ---------------------------------------------------------------------------
# Install: headers + CMake package exporting odraz::bsdf.
if(ODRAZ_BUILD_RENDERER)
  install(DIRECTORY include/odraz DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
else()
  # odraz/render.h is the renderer library's header: not without it.
  install(DIRECTORY include/odraz DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} PATTERN "render.h" EXCLUDE)
endif()
install(TARGETS odraz_bsdf EXPORT odrazTargets)
install(EXPORT odrazTargets NAMESPACE odraz::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/odraz)
configure_package_config_file(cmake/odrazConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/odrazConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/odraz)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/odrazConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/odrazConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/odrazConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/odraz)
# The command line and its data (share/odraz) are installed by apps/.

# ---------------------------------------------------------------------------
# A Debian package of the install tree: `cpack -G DEB` in the build folder
# (cmake/packaging.cmake).
include(cmake/packaging.cmake)
