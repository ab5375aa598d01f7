# Renderer internals, in layers (each links only the ones below):
#   common   errors, small utilities
#   scene    the only code that knows tinygltf
#   geometry the only code that knows Embree
#   image    the only code that knows OpenImageIO
#   render   integrators, lights, samplers, film
#   mpi      distributed rendering over MPI (optional: ODRAZ_WITH_MPI); CLI only
#   fit      fitting analytic models to measured BRDFs (Ceres); CLI and tests only
#   api      odraz::render, the installed shared library (include/odraz/render.h)
#
# The static libraries are also linked into that shared library: position
# independent code, and hidden symbols so that it exports its API only (and
# so that -fPIC costs no inlining: hidden functions cannot be interposed).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
add_library(odraz_common INTERFACE)
target_include_directories(odraz_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(odraz_common INTERFACE odraz::bsdf)

file(GLOB _scene CONFIGURE_DEPENDS scene/*.cpp)
add_library(odraz_scene STATIC ${_scene})
target_link_libraries(odraz_scene PUBLIC odraz_common PRIVATE TinyGLTF::TinyGLTF odraz_warnings)
# The decoders of compressed data (each file compiles to nothing without its
# ODRAZ_WITH_* = 1; undefined, as in the fuzz build, counts as 0); odraz_compression_libs is also what the tests' encoders link.
add_library(odraz_compression_libs INTERFACE)
foreach(_codec DRACO MESHOPT WEBP)
  if(ODRAZ_WITH_${_codec})
    target_compile_definitions(odraz_compression_libs INTERFACE ODRAZ_WITH_${_codec}=1)
  else()
    target_compile_definitions(odraz_compression_libs INTERFACE ODRAZ_WITH_${_codec}=0)
  endif()
endforeach()
if(ODRAZ_WITH_DRACO)
  # The static archive: Debian's libdraco.so also exports its own copy of
  # tinygltf and stb_image (Draco's glTF transcoder: another tinygltf, with
  # other struct layouts), which took the place of libtinygltf's symbols at
  # run time (a double free in the loader). From the archive only the
  # codec's objects are linked, provided that nothing undefined is left for
  # its tinygltf member to satisfy when the linker reaches it: libtinygltf
  # (by path, as CMake would move the target after its dependents) and the
  # libstb it needs come first. The test build.no_foreign_tinygltf checks
  # that odraz defines no tinygltf symbol of its own.
  find_library(ODRAZ_STB_LIBRARY NAMES stb libstb.so.0 REQUIRED)  # libstb0, a dependency of libtinygltf2d
  # (--no-as-needed: Debian's linker default --as-needed would otherwise not
  # let libstb resolve what libtinygltf needs.)
  target_link_libraries(odraz_compression_libs INTERFACE "$<TARGET_LINKER_FILE:TinyGLTF::TinyGLTF>"
                        "-Wl,--push-state,--no-as-needed" ${ODRAZ_STB_LIBRARY} "-Wl,--pop-state"
                        draco::draco_static)
endif()
if(ODRAZ_WITH_MESHOPT)
  target_link_libraries(odraz_compression_libs INTERFACE meshoptimizer::meshoptimizer)
endif()
if(ODRAZ_WITH_WEBP)
  target_link_libraries(odraz_compression_libs INTERFACE PkgConfig::WEBP)
endif()
target_link_libraries(odraz_scene PRIVATE odraz_compression_libs)

file(GLOB _geometry CONFIGURE_DEPENDS geometry/*.cpp)
add_library(odraz_geometry STATIC ${_geometry})
target_link_libraries(odraz_geometry PUBLIC odraz_scene PRIVATE embree TBB::tbb odraz_warnings)

file(GLOB _image CONFIGURE_DEPENDS image/*.cpp)
add_library(odraz_image STATIC ${_image})
target_link_libraries(odraz_image PUBLIC odraz_common PRIVATE OpenImageIO::OpenImageIO odraz_warnings)

file(GLOB _render CONFIGURE_DEPENDS render/*.cpp)
add_library(odraz_integrator STATIC ${_render})
target_link_libraries(odraz_integrator PUBLIC odraz_geometry odraz_image odraz_scene TBB::tbb Threads::Threads
                      PRIVATE odraz_warnings)
# odraz:version in the EXR attributes (render/exr_attributes.cpp).
target_compile_definitions(odraz_integrator PRIVATE ODRAZ_VERSION="${PROJECT_VERSION}")

# mpi: render::PassExchange over MPI (the only code that knows MPI), linked
# by the CLI only; without it `odraz render` is the same program minus mpirun.
if(ODRAZ_WITH_MPI)
  add_library(odraz_mpi STATIC mpi/mpi_exchange.cpp mpi/supervisor.cpp)
  target_link_libraries(odraz_mpi PUBLIC odraz_integrator PRIVATE MPI::MPI_CXX odraz_warnings)
endif()

add_library(odraz_render INTERFACE)
target_link_libraries(odraz_render INTERFACE odraz_integrator odraz_geometry odraz_image odraz_scene odraz_common)

# fit: Ceres-based fitting of analytic models to measured BRDFs. Linked only
# by the CLI and the fit tests (tests/fit/).
find_package(Ceres REQUIRED)
file(GLOB _fit CONFIGURE_DEPENDS fit/*.cpp)
add_library(odraz_fit STATIC ${_fit})
target_link_libraries(odraz_fit PUBLIC odraz_common PRIVATE odraz_scene Ceres::ceres odraz_warnings)

# odraz::render: the renderer as a shared library (libodraz_render.so) with
# the small public header include/odraz/render.h. Embree, OpenImageIO,
# tinygltf and TBB stay private link dependencies.
add_library(odraz_render_shared SHARED api/render_api.cpp)
add_library(odraz::render ALIAS odraz_render_shared)
set_target_properties(odraz_render_shared PROPERTIES
  OUTPUT_NAME odraz_render
  EXPORT_NAME render
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
target_include_directories(odraz_render_shared PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(odraz_render_shared PUBLIC cxx_std_17)
target_link_libraries(odraz_render_shared PRIVATE odraz_render odraz_warnings)
# Every symbol resolved at link time; none of the static libraries' exported.
target_link_options(odraz_render_shared PRIVATE -Wl,--no-undefined -Wl,--exclude-libs,ALL)

# Installed with its own export set, so that the package's render component
# is optional (cmake/odrazConfig.cmake.in); its header is installed with the
# others (the top-level include/odraz rule).
install(TARGETS odraz_render_shared EXPORT odrazRenderTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT odrazRenderTargets NAMESPACE odraz:: FILE odrazRenderTargets.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/odraz)
