cmake_minimum_required(VERSION 3.25)
project(brickray VERSION 0.1.0 LANGUAGES CXX)

# The link graph is the data flow: core <- read <- render <- composite <- deliver <- app.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(BRICKRAY_MPI "Build the MPI communicator (data-distributed rendering)" ON)
option(BRICKRAY_TESTS "Build the tests" ON)
option(BRICKRAY_BENCH "Build the Google Benchmark micro-benchmarks" ON)
# Highway targets left out of the kernel's dynamic dispatch. SSSE3 is never worth it; the
# sanitizer presets also drop AVX2 and SSE4 (AVX-512 and the baseline remain), because
# instrumenting every target of the kernel takes the better part of an hour on 2 cores.
set(BRICKRAY_HWY_DISABLED_TARGETS "HWY_SSSE3" CACHE STRING "Highway targets not compiled")

find_package(hwy REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(ZLIB REQUIRED)
# Debian's NIFTIConfig.cmake points at a library path that does not exist, so find the
# NIfTI-1 header (the on-disk header struct) directly; the reader does its own gzip streaming.
find_path(NIFTI1_INCLUDE_DIR nifti1.h PATH_SUFFIXES nifti REQUIRED)
if(BRICKRAY_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
endif()
# HDF5 and NetCDF: Debian's MPI builds (parallel HDF5, netCDF-4 over it) with MPI, the serial
# ones without, so that one process never loads two HDF5 libraries.
find_package(PkgConfig REQUIRED)
# (Distinct prefixes: both variants link "-lhdf5", and pkg-config's cached library paths are
# named after the prefix, so a build folder switched between them must not reuse the other's.)
if(BRICKRAY_MPI)
  pkg_check_modules(HDF5_MPI REQUIRED IMPORTED_TARGET hdf5-openmpi)
  pkg_check_modules(NETCDF_MPI REQUIRED IMPORTED_TARGET netcdf-mpi)
  set(BRICKRAY_HDF5 PkgConfig::HDF5_MPI PkgConfig::NETCDF_MPI)
else()
  pkg_check_modules(HDF5_SERIAL REQUIRED IMPORTED_TARGET hdf5-serial)
  pkg_check_modules(NETCDF_SERIAL REQUIRED IMPORTED_TARGET netcdf)
  set(BRICKRAY_HDF5 PkgConfig::HDF5_SERIAL PkgConfig::NETCDF_SERIAL)
endif()
# expat: the XML parser VTK's own readers use, here for the header of .vti files.
find_package(EXPAT REQUIRED)
# brickray serve: Boost.Beast (header-only; Boost.System is header-only since 1.69) for HTTP and
# WebSocket, libjpeg-turbo's TurboJPEG for interactive frames.
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)

add_compile_options(-Wall -Wextra)

function(brickray_stage name)
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${name}/*.cpp)
  list(FILTER _src EXCLUDE REGEX "/main\\.cpp$")
  add_library(brickray_${name} STATIC ${_src})
  target_include_directories(brickray_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(brickray_${name} PUBLIC ${ARGN})
endfunction()

brickray_stage(core nlohmann_json::nlohmann_json)
brickray_stage(read brickray_core ZLIB::ZLIB TBB::tbb ${BRICKRAY_HDF5} EXPAT::EXPAT)
target_include_directories(brickray_read PRIVATE ${NIFTI1_INCLUDE_DIR})
brickray_stage(render brickray_core hwy::hwy TBB::tbb)
target_compile_definitions(brickray_render PRIVATE
  "HWY_DISABLED_TARGETS=(${BRICKRAY_HWY_DISABLED_TARGETS})")
brickray_stage(composite brickray_render TBB::tbb)
brickray_stage(deliver brickray_composite PNG::PNG JPEG::JPEG PkgConfig::TURBOJPEG)
# The baseline renderers (VisIt's, for the paper's comparisons) sit on render and composite.
brickray_stage(baseline brickray_composite)
if(BRICKRAY_MPI)
  # The read stage uses MPI-IO and parallel HDF5; compositing uses point-to-point messages.
  target_link_libraries(brickray_read PUBLIC MPI::MPI_CXX)
  target_compile_definitions(brickray_read PUBLIC BRICKRAY_HAVE_MPI=1)
  target_link_libraries(brickray_composite PUBLIC MPI::MPI_CXX)
  target_compile_definitions(brickray_composite PUBLIC BRICKRAY_HAVE_MPI=1)
endif()

# The server of brickray serve: HTTP/WebSocket, token, static files, the shared state and its
# protocol. It knows frames only as JSON states and encoded bytes.
brickray_stage(serve brickray_deliver Boost::headers Threads::Threads)
target_compile_definitions(brickray_serve PUBLIC BOOST_ASIO_NO_DEPRECATED BOOST_BEAST_USE_STD_STRING_VIEW)

# The frame and the commands (everything but main) form a library so tests drive whole frames.
brickray_stage(app brickray_read brickray_deliver brickray_baseline brickray_serve)
add_executable(brickray ${CMAKE_CURRENT_SOURCE_DIR}/src/app/main.cpp)
target_link_libraries(brickray PRIVATE brickray_app CLI11::CLI11)

# The viewer's page: brickray serve looks for share/brickray/viewer next to its executable (this
# build tree: a link to the sources, so edits show without a build) or in its install prefix.
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/share/brickray)
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/viewer ${CMAKE_BINARY_DIR}/share/brickray/viewer
     SYMBOLIC)
include(GNUInstallDirs)
install(TARGETS brickray RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/viewer/ DESTINATION ${CMAKE_INSTALL_DATADIR}/brickray/viewer)

if(BRICKRAY_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(BRICKRAY_BENCH)
  add_subdirectory(bench)
endif()
