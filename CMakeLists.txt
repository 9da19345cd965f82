cmake_minimum_required(VERSION 3.20)
project(ets VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CHOLMOD REQUIRED)
find_package(NLopt REQUIRED)
find_package(CGAL REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Catch2 2 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)

# One library holds every module; each third-party library is linked PRIVATE and used by
# exactly one adapter file (see docs/design.md).
file(GLOB_RECURSE ETS_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.cpp)
list(FILTER ETS_SOURCES EXCLUDE REGEX ".*/src/main\\.cpp$")
add_library(ets_core STATIC ${ETS_SOURCES})
target_include_directories(ets_core PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_link_libraries(ets_core
  PUBLIC Eigen3::Eigen
  PRIVATE NLopt::nlopt CGAL::CGAL CHOLMOD::CHOLMOD tomlplusplus::tomlplusplus CLI11::CLI11
          OpenMP::OpenMP_CXX)  # pragmas in the kernels; omp.h only in src/parallel.cpp
target_compile_options(ets_core PRIVATE -Wall -Wextra -Wpedantic)
# EIGEN_DONT_PARALLELIZE: Eigen's own OpenMP products would split sums by thread count; the
# kernels parallelise over particles instead (include/ets/threads.h).
target_compile_definitions(ets_core PRIVATE CGAL_DISABLE_ROUNDING_MATH_CHECK EIGEN_DONT_PARALLELIZE)

add_executable(ets src/main.cpp)
target_link_libraries(ets PRIVATE ets_core)
set_target_properties(ets PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

enable_testing()
file(GLOB_RECURSE ETS_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*.cpp)
add_executable(ets_tests ${ETS_TESTS})
target_include_directories(ets_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(ets_tests PRIVATE ets_core Catch2::Catch2)
target_compile_definitions(ets_tests PRIVATE
  ETS_SOURCE_DIR="${CMAKE_SOURCE_DIR}" ETS_BINARY="$<TARGET_FILE:ets>")
add_dependencies(ets_tests ets)
include(Catch)
catch_discover_tests(ets_tests)
