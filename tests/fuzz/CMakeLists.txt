# libFuzzer targets for every parser and decoder, under AddressSanitizer and
# UndefinedBehaviorSanitizer. A project of its own (the main build is unchanged):
#   cmake -S tests/fuzz -B build-fuzz && cmake --build build-fuzz
# tests/fuzz/run.sh configures, builds and runs them; README.md says how.
cmake_minimum_required(VERSION 3.25)
# libFuzzer comes with clang only; set before project() so that the choice sticks.
if(NOT CMAKE_CXX_COMPILER)
  set(CMAKE_CXX_COMPILER clang++)
endif()
project(pdrd_fuzz LANGUAGES CXX)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz targets need clang++ (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# No build type: the flags below are the whole story, and NDEBUG stays undefined so that the
# assertions of Eigen and nlohmann::json (bounds, misuse) fire too.
set(CMAKE_BUILD_TYPE "")

get_filename_component(PDR_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

# The project's code and the targets alike: coverage for the fuzzer, every sanitizer report
# fatal (a report that only prints would let a run pass), and libstdc++'s own checks, which
# catch an index past a container's size where the memory is still in its capacity and ASan
# sees nothing wrong.
set(PDR_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
                   -fno-omit-frame-pointer -g -O1)
add_compile_options(${PDR_FUZZ_FLAGS} -D_GLIBCXX_ASSERTIONS -Wall -Wextra -Wshadow -Wpedantic)
add_link_options(-fsanitize=fuzzer,address,undefined)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_path(LIBSVM_INCLUDE_DIR libsvm/svm.h REQUIRED)
find_library(LIBSVM_LIBRARY svm REQUIRED)

# The parsers and everything they reach: protocol/, core/ (the calibration check builds a
# Pipeline; core/offline/, what only training and evaluation use, is left out), the daemon's
# config parser and the dataset folder names. A static library, so that each target links only
# the objects it uses.
file(GLOB PDR_FUZZ_PROJECT_SOURCES CONFIGURE_DEPENDS ${PDR_ROOT}/protocol/*.cpp ${PDR_ROOT}/core/*.cpp)
list(APPEND PDR_FUZZ_PROJECT_SOURCES ${PDR_ROOT}/server/config.cpp ${PDR_ROOT}/clients/io/dataset_names.cpp)
add_library(pdr_fuzz_project STATIC ${PDR_FUZZ_PROJECT_SOURCES})
target_include_directories(pdr_fuzz_project PUBLIC ${PDR_ROOT} ${LIBSVM_INCLUDE_DIR})
# Nearly every file includes these; parsing them once saves much of the build.
target_precompile_headers(pdr_fuzz_project PRIVATE <nlohmann/json.hpp> <Eigen/Core> <Eigen/Geometry> <map>
                                                   <optional> <string> <string_view> <vector>)
# config.cpp uses Asio's address parsing only, header-only here (the daemon compiles Asio once
# in server/boost_sources.cpp, which this build does not need).
target_link_libraries(pdr_fuzz_project PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json Boost::headers
                                              ${LIBSVM_LIBRARY})

# One executable per file fuzz_<name>.cpp; run.sh finds them by that name.
file(GLOB PDR_FUZZ_TARGETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(source ${PDR_FUZZ_TARGETS})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE pdr_fuzz_project)
  target_precompile_headers(${name} REUSE_FROM pdr_fuzz_project)
endforeach()
