# The viewer's tests: its pure modules in Node, and end to end in Debian's headless Chromium over
# the DevTools protocol (puppeteer-core, installed into the build tree by the fixture viewer.npm).
find_program(BRICKRAY_NODE node)
find_program(BRICKRAY_CHROMIUM chromium)
set(_node_modules ${CMAKE_BINARY_DIR}/viewer-node)
if(NOT BRICKRAY_NODE OR NOT BRICKRAY_CHROMIUM)
  # No skips: the tests exist and fail, naming what to install.
  add_test(NAME viewer.tools COMMAND sh -c "echo 'node or chromium is missing: run scripts/deps --test' >&2; exit 1")
  message(WARNING "node or chromium is missing, so the viewer tests fail: run scripts/deps --test")
  return()
endif()
set(_node ${BRICKRAY_NODE} --experimental-detect-module)
set(_here ${CMAKE_CURRENT_SOURCE_DIR})

add_test(NAME viewer.npm COMMAND bash ${_here}/npm_ci.sh ${_here} ${_node_modules})
set_tests_properties(viewer.npm PROPERTIES FIXTURES_SETUP viewer_node TIMEOUT 300)

add_test(NAME viewer.unit COMMAND ${_node} --test ${_here}/unit.test.mjs)
add_test(NAME viewer.colormaps COMMAND ${_node} ${_here}/colormaps_cli.mjs $<TARGET_FILE:brickray>)
set_tests_properties(viewer.unit viewer.colormaps PROPERTIES TIMEOUT 120)

# The end-to-end tests start a real engine (and mpirun): one at a time. Screenshots at 1280x720
# go to viewer-shots/ in the build tree.
set(_env BRICKRAY_NODE_MODULES=${_node_modules}/node_modules BRICKRAY_CHROMIUM=${BRICKRAY_CHROMIUM}
    OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
    OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1)
add_test(NAME viewer.e2e
  COMMAND ${_node} ${_here}/e2e.mjs $<TARGET_FILE:brickray> 1 ${CMAKE_BINARY_DIR}/viewer-shots)
# Time steps and variables: a NetCDF file that the test writes with ncgen (netcdf-bin).
add_test(NAME viewer.steps COMMAND ${_node} ${_here}/steps.mjs $<TARGET_FILE:brickray> ${CMAKE_BINARY_DIR}/viewer-shots)
set(_e2e viewer.e2e viewer.steps)
if(BRICKRAY_MPI)
  add_test(NAME mpi.viewer_e2e_np3
    COMMAND ${_node} ${_here}/e2e.mjs $<TARGET_FILE:brickray> 3 ${CMAKE_BINARY_DIR}/viewer-shots)
  list(APPEND _e2e mpi.viewer_e2e_np3)
endif()
set_tests_properties(${_e2e} PROPERTIES FIXTURES_REQUIRED viewer_node RUN_SERIAL TRUE TIMEOUT 480
  ENVIRONMENT "${_env}")
