cmake_minimum_required(VERSION 3.25)
project(ipsim VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(cmake/IpsimCompilerFlags.cmake)

# Found once here: world/, robot/ and the tests build Simbody translation units.
find_package(Simbody 3.7 REQUIRED CONFIG)

find_program(IPSIM_CCACHE ccache)
if(IPSIM_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${IPSIM_CCACHE})
endif()

# Where the shipped scenarios, golden files and shared data live; compiled into the binaries so
# that `ipsim run` finds its built-in default scenario and the tests find their inputs.
set(IPSIM_SOURCE_ROOT ${CMAKE_CURRENT_SOURCE_DIR})

option(IPSIM_BUILD_TESTS "Build the GoogleTest suite" ON)

add_subdirectory(common)
add_subdirectory(world)
add_subdirectory(robot)
add_subdirectory(sensors)
add_subdirectory(estimator)
add_subdirectory(selector)
add_subdirectory(app)
add_subdirectory(fuzz)

if(IPSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
