# CLI11 (Debian libcli11-dev, header-only) parses the odraz command line.
find_package(CLI11 CONFIG REQUIRED)
file(GLOB _odraz_sources CONFIGURE_DEPENDS odraz/*.cpp)
add_executable(odraz ${_odraz_sources})
target_link_libraries(odraz PRIVATE odraz_render odraz_fit odraz_warnings CLI11::CLI11)
# No path is compiled in: the executable finds its data from its own location
# (odraz/data_dir.h), so an installed prefix can be moved.
target_compile_definitions(odraz PRIVATE ODRAZ_VERSION="${PROJECT_VERSION}")
if(ODRAZ_WITH_MPI)
  target_link_libraries(odraz PRIVATE odraz_mpi)
  target_compile_definitions(odraz PRIVATE ODRAZ_WITH_MPI=1)
endif()
set_target_properties(odraz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/odraz)

# odraz's data, the one list of it: installed to PREFIX/share/odraz, and laid
# out in the build tree as links at apps/share/odraz (beside apps/odraz/, as
# share/ is beside bin/ when installed).
set(ODRAZ_DATA_FILES
  scenes
  scripts/plot_goniometric.py
  scripts/plot_study.py
  docs
  README.md
  LICENSE)
set(_stage ${CMAKE_CURRENT_BINARY_DIR}/share/odraz)
foreach(_item ${ODRAZ_DATA_FILES})
  get_filename_component(_dir ${_stage}/${_item} DIRECTORY)
  file(MAKE_DIRECTORY ${_dir})
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${_item} ${_stage}/${_item} SYMBOLIC)
  get_filename_component(_dest_dir ${CMAKE_INSTALL_DATADIR}/odraz/${_item} DIRECTORY)
  if(IS_DIRECTORY ${PROJECT_SOURCE_DIR}/${_item})
    install(DIRECTORY ${PROJECT_SOURCE_DIR}/${_item} DESTINATION ${_dest_dir})
  else()
    install(FILES ${PROJECT_SOURCE_DIR}/${_item} DESTINATION ${_dest_dir})
  endif()
endforeach()
install(TARGETS odraz RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# exrdiff: |A - B| of two renders (scripts/gallery's difference images).
add_executable(exrdiff exrdiff/exrdiff.cpp)
target_link_libraries(exrdiff PRIVATE odraz_image odraz_warnings)
set_target_properties(exrdiff PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/exrdiff)
