find_package(benchmark REQUIRED)
file(GLOB _bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
# bench_reduce: a program of its own (mpirun -n N bench_reduce), below.
list(FILTER _bench_sources EXCLUDE REGEX "bench_reduce\\.cpp$")
foreach(_src ${_bench_sources})
  get_filename_component(_name ${_src} NAME_WE)
  add_executable(${_name} ${_src})
  target_link_libraries(${_name} PRIVATE odraz::bsdf benchmark::benchmark odraz_warnings)
  target_compile_definitions(${_name} PRIVATE ODRAZ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(ODRAZ_BUILD_RENDERER AND _name MATCHES "render|kernels")
    target_link_libraries(${_name} PRIVATE odraz_render)
  endif()
endforeach()

# The reduction of a pass across ranks (mpi::Session::reduce), for the model
# of docs/distributed.md: `mpirun -n N bench_reduce`, `bench_reduce --local`.
if(ODRAZ_BUILD_RENDERER AND ODRAZ_WITH_MPI)
  add_executable(bench_reduce bench_reduce.cpp)
  target_link_libraries(bench_reduce PRIVATE odraz_mpi MPI::MPI_CXX odraz_warnings)
endif()
