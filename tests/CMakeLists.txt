find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per test file, so each area builds and fails on its own.
# Files named heavy_*.cpp hold the long sweeps: their tests are labelled
# "heavy" and left out of the default run (ctest -LE heavy is what the
# README's test command runs; ./scripts/test --heavy runs them). The sanitize
# preset, which only runs the default suite, does not build them
# (ODRAZ_BUILD_HEAVY_TESTS OFF).
function(odraz_add_test_dir dir label)
  file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/test_*.cpp)
  if(ODRAZ_BUILD_HEAVY_TESTS)
    file(GLOB _heavy CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/heavy_*.cpp)
    list(APPEND _sources ${_heavy})
  endif()
  foreach(_src ${_sources})
    get_filename_component(_name ${_src} NAME_WE)
    set(_target ${dir}_${_name})
    add_executable(${_target} ${_src})
    target_link_libraries(${_target} PRIVATE ${ARGN} GTest::gtest_main odraz_warnings)
    target_include_directories(${_target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(${_target} PRIVATE
      ODRAZ_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      ODRAZ_BINARY_DIR="${PROJECT_BINARY_DIR}")
    if(_name MATCHES "^heavy_")
      # A heavy file is one CTest test (its sweeps run in one process).
      add_test(NAME ${dir}.${_name} COMMAND ${_target})
      set_tests_properties(${dir}.${_name} PROPERTIES LABELS "${label};heavy" TIMEOUT 3600)
    elseif(dir STREQUAL "mpi")
      gtest_discover_tests(${_target} PROPERTIES LABELS "${label}" DISCOVERY_TIMEOUT 60
        ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1\\;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1\\;ASAN_OPTIONS=detect_leaks=0")
    else()
      gtest_discover_tests(${_target} PROPERTIES LABELS "${label}" DISCOVERY_TIMEOUT 60)
    endif()
  endforeach()
endfunction()

odraz_add_test_dir(bsdf bsdf odraz::bsdf)
if(ODRAZ_BUILD_RENDERER)
  odraz_add_test_dir(render render odraz_render)
  odraz_add_test_dir(cli cli odraz_render)
  odraz_add_test_dir(fit fit odraz_fit odraz_render)
  # The shared library through its public header (odraz_image only to read
  # written EXRs back).
  odraz_add_test_dir(api api odraz::render odraz_image)
  foreach(_cli_test cli_test_cli cli_test_study cli_test_kernel_cli cli_test_fit_cli cli_test_gltf_cli cli_test_merge_cli
                    api_test_render_api_merge)
    if(TARGET ${_cli_test})
      add_dependencies(${_cli_test} odraz)
    endif()
  endforeach()
  # mpirun -n 2 odraz render (tests/mpi): skipped, saying so, without MPI.
  # mpirun refuses root (CI runs as root) unless allowed; LeakSanitizer is
  # off for the ranks, whose Open MPI allocations outlive MPI_Finalize (the
  # sanitize preset would fail every rank at exit otherwise).
  odraz_add_test_dir(mpi mpi odraz_render)
  if(TARGET mpi_test_mpi_render)
    add_dependencies(mpi_test_mpi_render odraz)
    if(ODRAZ_WITH_MPI)
      target_compile_definitions(mpi_test_mpi_render PRIVATE ODRAZ_MPIEXEC="${MPIEXEC_EXECUTABLE}")
    endif()
  endif()
  # The compressed-glTF tests write their files with the libraries' encoders.
  if(TARGET render_test_compressed)
    target_link_libraries(render_test_compressed PRIVATE odraz_compression_libs)
  endif()
  # Draco's static archive carries a tinygltf of its own; the link order in
  # src/CMakeLists.txt keeps it out. Were it linked, odraz would define
  # tinygltf symbols itself (and use them in place of libtinygltf's).
  if(ODRAZ_WITH_DRACO)
    add_test(NAME build.no_foreign_tinygltf
             COMMAND sh -c "! nm -C \"$1\" | grep -E ' T (tinygltf::|stbi_)'" sh $<TARGET_FILE:odraz>)
    set_tests_properties(build.no_foreign_tinygltf PROPERTIES LABELS cli)
  endif()
  if(TARGET cli_test_exrdiff)
    add_dependencies(cli_test_exrdiff exrdiff)
  endif()
endif()

# The installed package: install into a scratch prefix, then configure,
# build and run the examples/ projects against it (tests/install/run_examples.cmake).
# Without the renderer only the odraz::bsdf example applies.
set(_examples bsdf)
if(ODRAZ_BUILD_RENDERER)
  set(_examples bsdf,render)
endif()
string(TOUPPER "${CMAKE_BUILD_TYPE}" _config)
add_test(NAME install.examples
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DBINARY_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install-work
    -DGENERATOR=${CMAKE_GENERATOR}
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -DCXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
    -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
    -DEXAMPLES=${_examples}
    "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
    "-DCXX_FLAGS_CONFIG=${CMAKE_CXX_FLAGS_${_config}}"
    "-DEXE_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install/run_examples.cmake)
set_tests_properties(install.examples PROPERTIES LABELS "install" TIMEOUT 600)

# The installed command line stands alone (tests/install/relocated_install.sh).
if(ODRAZ_BUILD_RENDERER)
  add_test(NAME install.relocated_prefix
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/relocated_install.sh ${PROJECT_BINARY_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/relocated-work)
  set_tests_properties(install.relocated_prefix PROPERTIES LABELS "install" TIMEOUT 600)
endif()
