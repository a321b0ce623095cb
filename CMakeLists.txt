cmake_minimum_required(VERSION 3.22)
project(durer VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(DURER_BUILD_TESTS "Build the GoogleTest suites" ON)

# Dependencies from Debian 12 packages, with the traps of their CMake files handled here
# (see ../shared/REFERENCE.md) rather than on any one machine.

find_package(Threads REQUIRED)
find_package(TBB REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

# Embree 3: the target is plain `embree`, without a namespace.
find_package(embree 3 REQUIRED)

# OpenImageIO: its exported target lists /usr/include/opencv4, which exists only when
# libopencv-dev is installed. Strip that directory so a machine without OpenCV configures.
find_package(OpenImageIO REQUIRED)
foreach(oiio_target OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util)
  if(TARGET ${oiio_target})
    get_target_property(oiio_includes ${oiio_target} INTERFACE_INCLUDE_DIRECTORIES)
    if(oiio_includes)
      list(FILTER oiio_includes EXCLUDE REGEX "opencv")
      set_target_properties(${oiio_target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${oiio_includes}")
    endif()
  endif()
endforeach()

# OpenColorIO: Debian installs its config in /usr/share/cmake, where find_package does not
# look; pkg-config finds it reliably.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO)
add_library(durer::OpenColorIO ALIAS PkgConfig::OCIO)

# tinygltf comes compiled (libtinygltf.so); never define TINYGLTF_IMPLEMENTATION.
find_path(TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
find_library(TINYGLTF_LIBRARY tinygltf REQUIRED)
add_library(durer_tinygltf INTERFACE)
target_include_directories(durer_tinygltf SYSTEM INTERFACE ${TINYGLTF_INCLUDE_DIR})
target_link_libraries(durer_tinygltf INTERFACE ${TINYGLTF_LIBRARY})
add_library(durer::tinygltf ALIAS durer_tinygltf)
# Draco (KHR_draco_mesh_compression): Debian's package installs a working CMake config, but
# libdraco exports a tinygltf of its own, built with other options (its static archive too).
# Whichever library comes first in the link wins the tinygltf symbols, so libdraco must come
# after libtinygltf: only durer_io links it, after durer::tinygltf; nothing else may name it.
find_package(draco REQUIRED)

# OpenSubdiv: the packaged CMake config refers to a static libosdCPU.a that Debian does not
# ship, so build an imported target for the shared library by hand.
find_path(OPENSUBDIV_INCLUDE_DIR opensubdiv/far/topologyRefiner.h REQUIRED)
find_library(OPENSUBDIV_CPU_LIBRARY osdCPU REQUIRED)
add_library(durer_opensubdiv INTERFACE)
target_include_directories(durer_opensubdiv SYSTEM INTERFACE ${OPENSUBDIV_INCLUDE_DIR})
target_link_libraries(durer_opensubdiv INTERFACE ${OPENSUBDIV_CPU_LIBRARY})
add_library(durer::OpenSubdiv ALIAS durer_opensubdiv)

# tinyobjloader: Debian's package exports tinyobjloader::tinyobjloader (float build).
find_package(tinyobjloader REQUIRED)

if(DURER_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
find_package(benchmark QUIET)

# Every target sees the project root, so includes read "renderer/ray.h".
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

add_subdirectory(renderer)
add_subdirectory(shading)
add_subdirectory(io)
add_subdirectory(apps)
if(DURER_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# libFuzzer targets of the scene readers (tests/fuzz/, run by scripts/fuzz); needs clang.
option(DURER_BUILD_FUZZERS "Build the libFuzzer targets (configure with CMAKE_CXX_COMPILER=clang++)" OFF)
if(DURER_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
