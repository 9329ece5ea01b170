cmake_minimum_required(VERSION 3.18)
project(fenestra LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra)
# Link-time optimisation in Release: a forward ray's work crosses files (sampling, scene
# queries, the camera's projection), and inlining across them measured 2-4% more rays per
# second on the daylit and furnished rooms (bench/ray_throughput.py, alternating runs).
include(CheckIPOSupported)
check_ipo_supported(RESULT ipo_supported LANGUAGES CXX)
if(ipo_supported)
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION_RELEASE ON)
endif()

# Debian's Python, the one Blender 3.4 embeds; not whatever python3 is first on PATH.
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python the module is built for")
find_package(Python 3.11 EXACT REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Qhull CONFIG REQUIRED)
# OpenImageIO's CMake package names a missing /usr/include/opencv4; its pkg-config file does not.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)

add_subdirectory(core)
add_subdirectory(core/bindings)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests/cpp)
endif()
add_subdirectory(bench)
