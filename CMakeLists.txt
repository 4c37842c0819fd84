cmake_minimum_required(VERSION 3.16)
# C is needed by MPI, which PCL's VTK dependency pulls in.
project(dsavoid VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(DSAVOID_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(DSAVOID_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(DSAVOID_BUILD_TESTS "Build the tests" ON)
option(DSAVOID_TSAN_TESTS
       "Build the world model's concurrency test with ThreadSanitizer" ON)
if(DSAVOID_SANITIZE)
  # ASan and TSan cannot be combined in one program.
  set(DSAVOID_TSAN_TESTS OFF)
endif()

if(DSAVOID_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# Python bindings (src/python): Debian's interpreter, which has NumPy (a
# pyenv `python3` on PATH may not).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
if(Python_FOUND AND pybind11_FOUND)
  set(_dsavoid_python_default ON)
else()
  set(_dsavoid_python_default OFF)
endif()
option(DSAVOID_BUILD_PYTHON "Build the Python module dsavoid (build/python)"
       ${_dsavoid_python_default})

# --- core: the avoidance core, Eigen only --------------------------------
file(GLOB DSAVOID_CORE_SOURCES CONFIGURE_DEPENDS src/core/*.cc)
add_library(dsavoid_core ${DSAVOID_CORE_SOURCES})
target_include_directories(dsavoid_core PUBLIC include)
target_link_libraries(dsavoid_core PUBLIC Eigen3::Eigen)
target_compile_options(dsavoid_core PRIVATE -Wall -Wextra)

# Later stages add themselves here (io, perception, library, sim, cli).
include(cmake/stages.cmake OPTIONAL)

# Stage python/ (cmake/stage_graph.cmake): the module `dsavoid`.
if(DSAVOID_BUILD_PYTHON AND TARGET dsavoid_sim AND TARGET dsavoid_perception)
  # The stage libraries it links go into a shared object.
  foreach(stage ${DSAVOID_STAGES})
    if(TARGET dsavoid_${stage})
      set_target_properties(dsavoid_${stage} PROPERTIES
                            POSITION_INDEPENDENT_CODE ON)
    endif()
  endforeach()
  file(GLOB _python_sources CONFIGURE_DEPENDS src/python/*.cc)
  pybind11_add_module(dsavoid_python ${_python_sources})
  set_target_properties(dsavoid_python PROPERTIES OUTPUT_NAME dsavoid
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
  target_include_directories(dsavoid_python PRIVATE ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(dsavoid_python PRIVATE dsavoid_stream dsavoid_plot dsavoid_library dsavoid_perception dsavoid_sensor dsavoid_sim
                        dsavoid_io dsavoid_core)
endif()

if(DSAVOID_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # One test executable per test source: tests/<stage>/<name>_test.cc.
  function(dsavoid_add_tests stage)
    file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/${stage}/*_test.cc)
    foreach(source ${sources})
      get_filename_component(name ${source} NAME_WE)
      add_executable(${name} ${source})
      target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main GTest::gmock)
      target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
      target_compile_definitions(${name} PRIVATE
        DSAVOID_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
        DSAVOID_BINARY_DIR="${CMAKE_BINARY_DIR}")
      gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
        PROPERTIES ENVIRONMENT "DSAVOID_BIN=${CMAKE_BINARY_DIR}/bin/dsavoid")
    endforeach()
  endfunction()
  dsavoid_add_tests(core dsavoid_core)
  if(TARGET dsavoid_python)
    # tests/python/*.py with pytest, on the built module.
    add_test(NAME python_tests
      COMMAND ${Python_EXECUTABLE} -m pytest -q ${CMAKE_SOURCE_DIR}/tests/python)
    set_tests_properties(python_tests PROPERTIES
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;DSAVOID_SOURCE_DIR=${CMAKE_SOURCE_DIR};DSAVOID_BIN=${CMAKE_BINARY_DIR}/bin/dsavoid")
  endif()
  if(COMMAND dsavoid_stage_tests)
    dsavoid_stage_tests()
  endif()
endif()

if(DSAVOID_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB bench_sources CONFIGURE_DEPENDS bench/*_bench.cc)
  foreach(source ${bench_sources})
    get_filename_component(name ${source} NAME_WE)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE dsavoid_core benchmark::benchmark)
    # bench/perception_*_bench.cc measure the perception stage.
    if(name MATCHES "^perception_" AND TARGET dsavoid_perception)
      target_link_libraries(${name} PRIVATE dsavoid_perception)
    endif()
    # bench/sensor_*_bench.cc measure the sensor stage (depth rendering).
    if(name MATCHES "^sensor_" AND TARGET dsavoid_sensor)
      target_link_libraries(${name} PRIVATE dsavoid_sensor)
      # configs/streams/default.yaml is the benchmark's scene.
      target_compile_definitions(${name} PRIVATE
        DSAVOID_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    endif()
    # The recognition bench's baseline is PCL's ICP.
    if(name STREQUAL "perception_recognition_bench" AND TARGET dsavoid_perception)
      find_package(PCL 1.10 REQUIRED COMPONENTS common registration)
      target_link_libraries(${name} PRIVATE ${PCL_LIBRARIES})
      target_include_directories(${name} SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
      target_compile_definitions(${name} PRIVATE ${PCL_DEFINITIONS})
    endif()
    # bench/plot_*_bench.cc measure the plot stage (on rendered scenes).
    if(name MATCHES "^plot_" AND TARGET dsavoid_plot AND TARGET dsavoid_sensor)
      target_link_libraries(${name} PRIVATE dsavoid_plot dsavoid_sensor)
      target_compile_definitions(${name} PRIVATE
        DSAVOID_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    endif()
    # bench/stream_*_bench.cc measure the closed loop (its control step).
    if(name MATCHES "^stream_" AND TARGET dsavoid_stream)
      target_link_libraries(${name} PRIVATE dsavoid_stream)
      target_compile_definitions(${name} PRIVATE
        DSAVOID_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    endif()
    # bench/library_*_bench.cc measure the library stage (the world model).
    if(name MATCHES "^library_" AND TARGET dsavoid_library)
      target_link_libraries(${name} PRIVATE dsavoid_library)
    endif()
    # bench/io_*_bench.cc measure the io stage (the CSV numbers).
    if(name MATCHES "^io_" AND TARGET dsavoid_io)
      target_link_libraries(${name} PRIVATE dsavoid_io)
    endif()
  endforeach()
endif()
