include(GoogleTest)

# How long CMake waits for a test binary to list its tests at build time. 60 s is plenty for a
# normal build; scripts/sanitize raises it, since a sanitizer build on a loaded machine can
# take longer just to start (OIIO pulls in about 265 shared libraries).
set(DURER_TEST_DISCOVERY_TIMEOUT 60 CACHE STRING "Seconds gtest_discover_tests waits for --gtest_list_tests")

# The LD_PRELOAD shim of fault_injection_test.cpp: fsync fails as on a full disk.
add_library(durer_fsync_failure_shim MODULE fsync_failure_shim.cpp)
target_link_libraries(durer_fsync_failure_shim PRIVATE ${CMAKE_DL_LIBS})
# The LD_PRELOAD shim of batch_kill_resume_test.cpp: SIGKILL just before the Nth file call.
add_library(durer_kill_shim MODULE kill_shim.cpp)
target_link_libraries(durer_kill_shim PRIVATE ${CMAKE_DL_LIBS})

# The data the tests read lives in tests/data: the Khronos glTF models as they are, and the SPD
# scenes packed in spd.tar.gz (667 KB for 4.9 MB of NFF text), unpacked here into the build tree.
set(DURER_TEST_SPD_ARCHIVE ${CMAKE_CURRENT_SOURCE_DIR}/data/spd.tar.gz)
set(DURER_TEST_SPD_DIR ${CMAKE_CURRENT_BINARY_DIR}/data/spd)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${DURER_TEST_SPD_ARCHIVE})
file(REMOVE_RECURSE ${DURER_TEST_SPD_DIR})
file(ARCHIVE_EXTRACT INPUT ${DURER_TEST_SPD_ARCHIVE} DESTINATION ${DURER_TEST_SPD_DIR})

# One executable per suite, named for the concept it tests; each links only what it needs.
function(durer_test name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE durer_assembly durer_io durer_shading durer_renderer GTest::gtest GTest::gtest_main
    nlohmann_json::nlohmann_json fmt::fmt)
  target_compile_definitions(${name} PRIVATE
    DURER_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DURER_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    DURER_TEST_SPD_DIR="${DURER_TEST_SPD_DIR}"
    DURER_BINARY="$<TARGET_FILE:durer>"
    DURER_FSYNC_FAILURE_SHIM="$<TARGET_FILE:durer_fsync_failure_shim>")
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  add_dependencies(${name} durer durer_fsync_failure_shim)
  # The texture files the tests' scenes make go to the build tree, not the user's cache.
  gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_BINARY_DIR} DISCOVERY_TIMEOUT ${DURER_TEST_DISCOVERY_TIMEOUT}
    PROPERTIES ENVIRONMENT "DURER_TEXTURE_CACHE=${CMAKE_BINARY_DIR}/texture-cache")
endfunction()

file(GLOB test_sources CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(source ${test_sources})
  get_filename_component(name ${source} NAME_WE)
  durer_test(${name} test_support.cpp)
endforeach()
# The Draco test encodes its own compressed mesh with Draco's encoder, which it gets from
# durer_io's link to libdraco. Naming draco::draco here would put libdraco before libtinygltf
# (see the top-level CMakeLists.txt), and its tinygltf would then win.

target_compile_definitions(batch_kill_resume_test PRIVATE DURER_KILL_SHIM="$<TARGET_FILE:durer_kill_shim>")
add_dependencies(batch_kill_resume_test durer_kill_shim)

# docs/scene.schema.json against durer's JSON reader, with python3-jsonschema. Debian's
# interpreter first, which python3-jsonschema (scripts/setup) installs for; the test fails,
# rather than skips, where the module is missing.
find_program(DURER_PYTHON3 python3 HINTS /usr/bin REQUIRED)
add_test(NAME scene_schema COMMAND ${DURER_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scene_schema_test.py)
