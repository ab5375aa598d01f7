# CLI11 (Debian libcli11-dev, header-only) parses the odraz command line.
find_package(CLI11 CONFIG REQUIRED)
file(GLOB _odraz_sources CONFIGURE_DEPENDS odraz/*.cpp)
add_executable(odraz ${_odraz_sources})
target_link_libraries(odraz PRIVATE odraz_render odraz_fit odraz_warnings CLI11::CLI11)
target_compile_definitions(odraz PRIVATE ODRAZ_VERSION="${PROJECT_VERSION}"
                           ODRAZ_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts"
                           ODRAZ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(odraz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/odraz)

# exrdiff: |A - B| of two renders (scripts/gallery's difference images).
add_executable(exrdiff exrdiff/exrdiff.cpp)
target_link_libraries(exrdiff PRIVATE odraz_image odraz_warnings)
set_target_properties(exrdiff PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/exrdiff)
