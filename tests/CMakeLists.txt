# One GoogleTest executable per stage folder; shell tests of the command line in app/.
find_package(GTest REQUIRED)
include(GoogleTest)

# The real volumes (tests/data/prepare.py lists them): the fixture data.prepare makes them in the
# build tree from the Debian packages that ship them (scripts/deps --test installs those) and
# fails, naming the package, when one is missing. Every test requires it, so none runs without
# its data. (A plain variable: a cached value from an older build folder must not win.)
unset(BRICKRAY_DATA_DIR CACHE)
set(BRICKRAY_DATA_DIR "${CMAKE_BINARY_DIR}/testdata")
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME data.prepare
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/data/prepare.py ${BRICKRAY_DATA_DIR})
set_tests_properties(data.prepare PROPERTIES FIXTURES_SETUP brickray_data TIMEOUT 120)

foreach(stage core read render composite deliver serve app)
  file(GLOB _t CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/*.cpp)
  if(_t)
    add_executable(test_${stage} ${_t})
    target_link_libraries(test_${stage} PRIVATE brickray_${stage} brickray_read GTest::gtest_main)
    target_include_directories(test_${stage} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(test_${stage} PRIVATE
      BRICKRAY_DATA_DIR="${BRICKRAY_DATA_DIR}" BRICKRAY_EXE="$<TARGET_FILE:brickray>")
    gtest_discover_tests(test_${stage} DISCOVERY_MODE PRE_TEST TEST_PREFIX "${stage}."
      PROPERTIES FIXTURES_REQUIRED brickray_data)
  endif()
endforeach()

# Command-line tests: each tests/app/cli_*.sh gets the binary and the data folder (lib.sh is
# their shared helper, not a test).
file(GLOB _sh CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/cli_*.sh)
foreach(script ${_sh})
  get_filename_component(_n ${script} NAME_WE)
  add_test(NAME app.${_n} COMMAND bash ${script} $<TARGET_FILE:brickray> ${BRICKRAY_DATA_DIR})
  set_tests_properties(app.${_n} PROPERTIES TIMEOUT 300 FIXTURES_REQUIRED brickray_data)
endforeach()

# Real MPI (mpirun --oversubscribe) at several rank counts, when built with MPI.
if(BRICKRAY_MPI)
  find_program(MPIEXEC_PROGRAM NAMES mpirun mpiexec)
  file(GLOB _mpi CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_*.sh)
  foreach(script ${_mpi})
    get_filename_component(_n ${script} NAME_WE)
    add_test(NAME mpi.${_n} COMMAND bash ${script} $<TARGET_FILE:brickray> ${BRICKRAY_DATA_DIR})
    # OpenMPI's own start-up allocations (strdup in dlopened MCA components) are never freed, so
    # LeakSanitizer fails every rank of an asan build at exit; address and UB checks stay on.
    set_tests_properties(mpi.${_n} PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE
      ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0" FIXTURES_REQUIRED brickray_data)
  endforeach()
  # The MPI communicator's messages, whole and in order, at 2 and 3 ranks.
  add_executable(test_mpi_communicator ${CMAKE_CURRENT_SOURCE_DIR}/mpi/communicator.cpp)
  target_link_libraries(test_mpi_communicator PRIVATE brickray_composite)
  foreach(np 2 3)
    add_test(NAME mpi.communicator_np${np}
      COMMAND ${MPIEXEC_PROGRAM} --oversubscribe --allow-run-as-root -np ${np}
              $<TARGET_FILE:test_mpi_communicator>)
    set_tests_properties(mpi.communicator_np${np} PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE
      ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0;OMPI_MCA_rmaps_base_oversubscribe=1")
  endforeach()
  # scripts/evaluate end to end at its tiny --smoke size: report, plots and the stats' numbers
  # (Debian's python3, which has matplotlib).
  add_test(NAME scripts.evaluate
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/evaluate_smoke.py
            ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  set_tests_properties(scripts.evaluate PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE
    ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
endif()

# auto against the fastest compositor as scripts/evaluate and bench/cost_report.sh judge it
# (bench/evaluate/autopick.py), on synthetic stats.
add_test(NAME scripts.autopick
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/autopick_test.py ${CMAKE_SOURCE_DIR})

# The set-up scripts (scripts/, .ci/run) on a copy with stubbed apt-get and cmake.
add_test(NAME setup.scripts
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/setup_scripts.sh ${CMAKE_SOURCE_DIR})

# brickray serve: the engine over real sockets (tests/serve/serve_*.py; Python's standard library
# is the HTTP and WebSocket client; serve_lib.py is their shared helper, not a test). The still
# tests run alone and under mpirun -np 3.
file(GLOB _serve CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/serve/serve_*.py)
list(FILTER _serve EXCLUDE REGEX "serve_lib\\.py$")
foreach(script ${_serve})
  get_filename_component(_n ${script} NAME_WE)
  add_test(NAME serve.${_n}
    COMMAND ${Python3_EXECUTABLE} ${script} $<TARGET_FILE:brickray> ${BRICKRAY_DATA_DIR})
  set_tests_properties(serve.${_n} PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE
    ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
endforeach()
if(BRICKRAY_MPI)
  add_test(NAME serve.serve_still_mpi3
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/serve/serve_still.py
            $<TARGET_FILE:brickray> ${BRICKRAY_DATA_DIR} 3)
  set_tests_properties(serve.serve_still_mpi3 PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE
    ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
endif()

# The browser viewer of brickray serve: Node unit tests and headless-Chromium end-to-end tests.
add_subdirectory(viewer)
