# A program using the renderer library, odraz::render (libodraz_render.so,
# header odraz/render.h), from an installed odraz (docs/library.md):
#   cmake -S examples/render -B build-render -DCMAKE_PREFIX_PATH=/path/to/prefix
#   cmake --build build-render && build-render/render_example out.exr
cmake_minimum_required(VERSION 3.25)
project(odraz_render_example LANGUAGES CXX)
find_package(odraz 0.1 REQUIRED COMPONENTS render)
add_executable(render_example render_example.cpp)
target_compile_features(render_example PRIVATE cxx_std_17)
target_link_libraries(render_example PRIVATE odraz::render)
