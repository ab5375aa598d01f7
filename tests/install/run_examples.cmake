# The installed package, as a downstream project sees it: installs the build
# tree into WORK_DIR/prefix, then configures, builds and runs the examples
# named in EXAMPLES (comma-separated: bsdf, render; examples/bsdf uses
# odraz::bsdf, examples/render odraz::render) against that prefix only. Fails on any step's non-zero exit.
#
# The examples are compiled with the build's own compiler, build type and
# flags (CXX_FLAGS, CXX_FLAGS_CONFIG, EXE_LINKER_FLAGS): in the sanitize
# preset the installed libodraz_render.so is built with ASan/UBSan, whose
# runtime must then be linked into the executable too (as it is into the
# project's own tests), not loaded late as a dependency of the library.
cmake_policy(VERSION 3.25)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
function(run_step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "step failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
endfunction()

set(prefix ${WORK_DIR}/prefix)
run_step(${CMAKE_COMMAND} --install ${BINARY_DIR} --prefix ${prefix})

string(TOUPPER "${BUILD_TYPE}" _config)
string(REPLACE "," ";" examples "${EXAMPLES}")
foreach(example IN LISTS examples)
  set(build ${WORK_DIR}/${example})
  run_step(${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/${example} -B ${build} -G ${GENERATOR}
           -DCMAKE_PREFIX_PATH=${prefix}
           -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
           -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
           -DCMAKE_CXX_COMPILER_LAUNCHER=${CXX_COMPILER_LAUNCHER}
           -DCMAKE_BUILD_TYPE=${BUILD_TYPE}
           "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}"
           "-DCMAKE_CXX_FLAGS_${_config}=${CXX_FLAGS_CONFIG}"
           "-DCMAKE_EXE_LINKER_FLAGS=${EXE_LINKER_FLAGS}")
  # Guard: the package found must be the one just installed.
  file(STRINGS ${build}/CMakeCache.txt odraz_dir REGEX "^odraz_DIR:")
  if(NOT odraz_dir MATCHES "=${prefix}/")
    message(FATAL_ERROR "examples/${example} found odraz elsewhere: ${odraz_dir} (expected under ${prefix})")
  endif()
  run_step(${CMAKE_COMMAND} --build ${build})
endforeach()

run_step(${WORK_DIR}/bsdf/bsdf_example)
if("render" IN_LIST examples)
  run_step(${WORK_DIR}/render/render_example ${WORK_DIR}/render/out.exr)
  if(NOT EXISTS ${WORK_DIR}/render/out.exr)
    message(FATAL_ERROR "render_example wrote no ${WORK_DIR}/render/out.exr")
  endif()
endif()
