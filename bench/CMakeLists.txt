find_package(benchmark REQUIRED)
file(GLOB _b CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(_b)
  add_executable(brickray_microbench ${_b})
  target_link_libraries(brickray_microbench PRIVATE brickray_app benchmark::benchmark)
endif()

# The MPI ping-pong of docs/perf.md: plain MPI against brickray's communicator and auto's
# measurement (mpirun -np 2 build/release/bench/brickray_mpi_pingpong).
if(BRICKRAY_MPI)
  add_executable(brickray_mpi_pingpong ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_pingpong.cpp)
  target_link_libraries(brickray_mpi_pingpong PRIVATE brickray_composite)
endif()
