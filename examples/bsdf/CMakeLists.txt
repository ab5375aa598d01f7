# A program using only the header-only lobe library, odraz::bsdf, from an
# installed odraz (docs/library.md). Build it against an install prefix:
#   cmake -S examples/bsdf -B build-bsdf -DCMAKE_PREFIX_PATH=/path/to/prefix
#   cmake --build build-bsdf && build-bsdf/bsdf_example
cmake_minimum_required(VERSION 3.25)
project(odraz_bsdf_example LANGUAGES CXX)
find_package(odraz 0.1 REQUIRED COMPONENTS bsdf)
add_executable(bsdf_example bsdf_example.cpp)
target_link_libraries(bsdf_example PRIVATE odraz::bsdf)
