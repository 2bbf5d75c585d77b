cmake_minimum_required(VERSION 3.25)
project(pdrd VERSION 0.1 LANGUAGES CXX)
include(GNUInstallDirs)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(PDR_WERROR "Treat warnings as errors (on in CI)" OFF)
option(PDR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PDR_BUILD_TESTS "Build the test binaries (tests/unit, tests/daemon, tests/dataset)" ON)
option(PDR_DATASET_TESTS "With PDR_BUILD_TESTS: also tests/dataset, which reads ../shared/datasets" ON)
option(PDR_BENCHMARKS "Build the Google Benchmark targets (tests/bench)" OFF)

add_compile_options(-Wall -Wextra -Wshadow -Wpedantic)
if(PDR_WERROR)
  add_compile_options(-Werror)
endif()
if(PDR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_path(LIBSVM_INCLUDE_DIR libsvm/svm.h REQUIRED)
find_library(LIBSVM_LIBRARY svm REQUIRED)

# Datasets live beside the project, never inside it (see README).
set(PDR_DATASETS_DIR "${CMAKE_SOURCE_DIR}/../shared/datasets" CACHE PATH "Shared real recordings")

# core: the PDR library that runs live. Pure computation: no I/O, threads or global state.
file(GLOB PDR_CORE_SOURCES CONFIGURE_DEPENDS core/*.cpp)
add_library(pdr_core STATIC ${PDR_CORE_SOURCES})
target_include_directories(pdr_core PUBLIC ${CMAKE_SOURCE_DIR} ${LIBSVM_INCLUDE_DIR})
target_link_libraries(pdr_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json ${LIBSVM_LIBRARY})

# core/offline: what only training and evaluation use (the daemon never links it).
file(GLOB PDR_OFFLINE_SOURCES CONFIGURE_DEPENDS core/offline/*.cpp)
add_library(pdr_offline STATIC ${PDR_OFFLINE_SOURCES})
target_link_libraries(pdr_offline PUBLIC pdr_core)

# protocol: wire and file formats, parsed from bytes, no I/O.
file(GLOB PDR_PROTOCOL_SOURCES CONFIGURE_DEPENDS protocol/*.cpp)
add_library(pdr_protocol STATIC ${PDR_PROTOCOL_SOURCES})
target_link_libraries(pdr_protocol PUBLIC pdr_core)

# clients/io: reading recordings and models from disk for the command-line tools.
file(GLOB PDR_IO_SOURCES CONFIGURE_DEPENDS clients/io/*.cpp)
add_library(pdr_io STATIC ${PDR_IO_SOURCES})
target_link_libraries(pdr_io PUBLIC pdr_protocol)
target_compile_definitions(pdr_io PRIVATE PDR_DEFAULT_DATASETS_DIR="${PDR_DATASETS_DIR}"
                                          PDR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# pdr: the offline tool; its subcommands are a library so that tests can call them.
file(GLOB PDR_CLI_SOURCES CONFIGURE_DEPENDS clients/pdr/*.cpp)
list(REMOVE_ITEM PDR_CLI_SOURCES ${CMAKE_SOURCE_DIR}/clients/pdr/main.cpp)
add_library(pdr_cli STATIC ${PDR_CLI_SOURCES})
find_package(CLI11 REQUIRED)  # clients/pdr/args.cpp
target_link_libraries(pdr_cli PUBLIC pdr_io pdr_offline pdr_net)  # replay and load use server/client.hpp
target_link_libraries(pdr_cli PRIVATE CLI11::CLI11)
add_executable(pdr clients/pdr/main.cpp)
target_link_libraries(pdr PRIVATE pdr_cli)
target_compile_definitions(pdr PRIVATE PDR_VERSION="${PROJECT_VERSION}")  # pdr --version

find_package(Boost 1.74 REQUIRED)
find_package(spdlog REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED)  # TLS: HTTPS and WSS
# libmosquitto (Debian's libmosquitto-dev ships no CMake package): publishing to MQTT.
find_path(MOSQUITTO_INCLUDE_DIR mosquitto.h REQUIRED)
find_library(MOSQUITTO_LIBRARY mosquitto REQUIRED)

# net: Asio and Beast compiled once (server/boost_sources.cpp) and the phone-side client of the
# wire protocol, shared by pdrd and by `pdr replay` and `pdr load`, which need no SQLite.
add_library(pdr_net STATIC server/boost_sources.cpp server/client.cpp)
target_include_directories(pdr_net PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(pdr_net PUBLIC Boost::headers Threads::Threads OpenSSL::SSL OpenSSL::Crypto)
target_compile_definitions(pdr_net PUBLIC BOOST_ASIO_SEPARATE_COMPILATION BOOST_BEAST_SEPARATE_COMPILATION
                                          BOOST_ASIO_NO_DEPRECATED)

# server: the daemon pdrd; its parts are a library so that the daemon tests can use them.
file(GLOB PDR_SERVER_SOURCES CONFIGURE_DEPENDS server/*.cpp)
list(REMOVE_ITEM PDR_SERVER_SOURCES ${CMAKE_SOURCE_DIR}/server/main.cpp ${CMAKE_SOURCE_DIR}/server/boost_sources.cpp
                 ${CMAKE_SOURCE_DIR}/server/client.cpp)
add_library(pdr_server STATIC ${PDR_SERVER_SOURCES})
target_link_libraries(pdr_server PUBLIC pdr_protocol pdr_net spdlog::spdlog SQLite::SQLite3 ${MOSQUITTO_LIBRARY})
target_include_directories(pdr_server PRIVATE ${MOSQUITTO_INCLUDE_DIR})
target_compile_definitions(pdr_server PUBLIC PDR_VERSION="${PROJECT_VERSION}")  # --version, pdrd_build_info
# The web dashboard (clients/dashboard/) is compiled into pdr_server: an installed pdrd needs no path.
file(GLOB PDR_DASHBOARD_FILES CONFIGURE_DEPENDS clients/dashboard/*)
set(PDR_DASHBOARD_SOURCE ${CMAKE_BINARY_DIR}/generated/dashboard_files.cpp)
add_custom_command(OUTPUT ${PDR_DASHBOARD_SOURCE}
                   COMMAND ${CMAKE_COMMAND} -DINPUT_DIR=${CMAKE_SOURCE_DIR}/clients/dashboard
                           -DOUTPUT=${PDR_DASHBOARD_SOURCE} -P ${CMAKE_SOURCE_DIR}/cmake/embed_files.cmake
                   DEPENDS ${PDR_DASHBOARD_FILES} ${CMAKE_SOURCE_DIR}/cmake/embed_files.cmake
                   COMMENT "Embedding clients/dashboard/ into pdrd" VERBATIM)
target_sources(pdr_server PRIVATE ${PDR_DASHBOARD_SOURCE})
add_executable(pdrd server/main.cpp)
target_link_libraries(pdrd PRIVATE pdr_server)

install(TARGETS pdrd pdr RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES deploy/models/modes-default.json DESTINATION ${CMAKE_INSTALL_DATADIR}/pdrd)
install(FILES README.md protocol/WIRE_PROTOCOL.md protocol/RECORDING_FORMAT.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

# Three test binaries: unit (core, protocol and the clients' libraries: neither the daemon nor
# the datasets), dataset (reads ../shared) and daemon (the server library and the real pdrd and
# pdr). ctest labels them unit, dataset and daemon; the daemon tests that also read the
# datasets (suites named *DatasetTest) are daemon_dataset, which `ctest -L daemon` and
# `-L dataset` both select (labels are regular expressions there).
if(PDR_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  include(GoogleTest)
  set(kinds unit daemon)
  if(PDR_DATASET_TESTS)
    list(APPEND kinds dataset)
  endif()
  foreach(kind ${kinds})
    file(GLOB sources CONFIGURE_DEPENDS tests/${kind}/*_test.cpp)
    add_executable(pdr_${kind}_tests ${sources})
    target_link_libraries(pdr_${kind}_tests PRIVATE pdr_cli GTest::gtest_main)
  endforeach()
  gtest_discover_tests(pdr_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
  if(PDR_DATASET_TESTS)
    gtest_discover_tests(pdr_dataset_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS dataset)
  endif()

  target_link_libraries(pdr_daemon_tests PRIVATE pdr_server)
  add_dependencies(pdr_daemon_tests pdrd pdr)  # they start the real daemon and `pdr replay`
  # The daemon tests start these binaries ($PDRD overrides the daemon).
  target_compile_definitions(pdr_daemon_tests PRIVATE PDRD_BINARY="$<TARGET_FILE:pdrd>" PDR_BINARY="$<TARGET_FILE:pdr>")
  gtest_discover_tests(pdr_daemon_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "-*DatasetTest*" PROPERTIES LABELS daemon)
  gtest_discover_tests(pdr_daemon_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "*DatasetTest*"
                       PROPERTIES LABELS daemon_dataset)

  # The tree is formatted by .clang-format (CONTRIBUTING.md); label format.
  add_test(NAME clang_format COMMAND ${CMAKE_SOURCE_DIR}/tests/check-format.sh)
  set_tests_properties(clang_format PROPERTIES LABELS format SKIP_RETURN_CODE 77)
endif()

if(PDR_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB PDR_BENCH_SOURCES CONFIGURE_DEPENDS tests/bench/*_bench.cpp)
  add_executable(pdr_bench ${PDR_BENCH_SOURCES})
  target_link_libraries(pdr_bench PRIVATE pdr_io benchmark::benchmark_main)
endif()
