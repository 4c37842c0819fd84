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
# The sanitized slice of every test run (docs/reliability.md): each of these
# stages also gets a twin library dsavoid_<stage>_asan built with ASan +
# UBSan, and each of its tests a twin executable <test>_asan (the same test
# objects, linked to the twins), run by ctest as asan/<Suite>.<Case>. No
# PCL, CGAL or VTK in these stages, so the twins build in minutes.
set(DSAVOID_SANITIZED_STAGES "core;geometry;io;sim" CACHE STRING
    "Stages whose tests also run against ASan + UBSan builds of the stages")
set(DSAVOID_SANITIZER_FLAGS -fsanitize=address,undefined
    -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
# The tests' own translation units are compiled with -O1: the code under
# test is the stage libraries, built as the build type says (-O3 in
# Release); -O1 takes a quarter off the tests' compile time (simulator_test:
# 32.4 s of CPU at -O3, 24.8 s at -O1) and gives the same floating-point
# results (no -ffast-math either way). Empty: the build type's flags.
set(DSAVOID_TEST_OPTIMIZATION "-O1" CACHE STRING
    "Optimization flag of the tests' own sources (empty: the build type's)")
# LLVM's lld links the ~200 test and bench programs against the static stage
# libraries 2-4x faster than GNU ld (stream_loop_test: 3.8 s -> 1.0 s of wall
# time); the programs are the same. Executables only: the Python module is
# built with GCC's LTO (pybind11's default), whose objects lld cannot read.
# Off, or lld missing: the default linker.
option(DSAVOID_USE_LLD "Link with lld when the compiler accepts -fuse-ld=lld"
       ON)
if(DSAVOID_USE_LLD)
  include(CheckCXXSourceCompiles)
  set(CMAKE_REQUIRED_LINK_OPTIONS -fuse-ld=lld)
  check_cxx_source_compiles("int main() { return 0; }" DSAVOID_HAVE_LLD)
  unset(CMAKE_REQUIRED_LINK_OPTIONS)
  if(DSAVOID_HAVE_LLD)
    string(APPEND CMAKE_EXE_LINKER_FLAGS " -fuse-ld=lld")
  endif()
endif()
if(DSAVOID_SANITIZE)
  # ASan and TSan cannot be combined in one program; everything is
  # sanitized already, so no twins.
  set(DSAVOID_TSAN_TESTS OFF)
  set(DSAVOID_SANITIZED_STAGES "")
endif()

if(DSAVOID_SANITIZE)
  # -O1 -g1 (last on the command line, so they win over the build type's):
  # quick to compile, line numbers in every report.
  add_compile_options(${DSAVOID_SANITIZER_FLAGS} -O1 -g1)
  add_link_options(-fsanitize=address,undefined)
  # Under ASan (__SANITIZE_ADDRESS__) Eigen stops trusting glibc's malloc
  # to be 16-byte aligned and switches to its own aligned_malloc/free,
  # which keep the original pointer before the block. Debian's PCL is
  # built without ASan and allocates with plain malloc, so a point cloud
  # allocated inside libpcl_* and freed in our code read 8 bytes before the
  # block (heap-buffer-overflow in handmade_aligned_free: the whole-suite
  # sanitized run, CloudFilterTest.CropBoxIsInclusive). Keep PCL's choice:
  # glibc on x86-64 aligns to 16, Eigen's default alignment here.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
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

# dsavoid_sanitized_twin(<stage>): dsavoid_<stage>_asan, the stage's library
# again from the same sources with the same usage requirements, compiled
# with ASan + UBSan (-O1 -g1) and linked to the twins of the stages it
# links. Call after the stage's own target_link_libraries.
function(dsavoid_sanitized_twin stage)
  if(NOT stage IN_LIST DSAVOID_SANITIZED_STAGES OR NOT TARGET dsavoid_${stage})
    return()
  endif()
  set(lib dsavoid_${stage})
  get_target_property(sources ${lib} SOURCES)
  add_library(${lib}_asan STATIC EXCLUDE_FROM_ALL ${sources})
  foreach(prop INCLUDE_DIRECTORIES COMPILE_DEFINITIONS
               INTERFACE_INCLUDE_DIRECTORIES INTERFACE_COMPILE_DEFINITIONS
               INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
    get_target_property(value ${lib} ${prop})
    if(value)
      set_property(TARGET ${lib}_asan PROPERTY ${prop} "${value}")
    endif()
  endforeach()
  get_target_property(links ${lib} LINK_LIBRARIES)
  set(mapped "")
  foreach(l ${links})
    if(l MATCHES "^dsavoid_(.*)$" AND CMAKE_MATCH_1 IN_LIST DSAVOID_SANITIZED_STAGES)
      list(APPEND mapped ${l}_asan)
    else()
      list(APPEND mapped ${l})
    endif()
  endforeach()
  target_link_libraries(${lib}_asan PUBLIC ${mapped})
  # -U__SANITIZE_ADDRESS__: Eigen trusts glibc's malloc alignment only when
  # it is not defined; the twins share Eigen's inline functions with the
  # uninstrumented test objects, so both must allocate and free alike.
  target_compile_options(${lib}_asan PRIVATE ${DSAVOID_SANITIZER_FLAGS} -O1 -g1
                         -U__SANITIZE_ADDRESS__)
  target_link_options(${lib}_asan INTERFACE ${DSAVOID_SANITIZER_FLAGS})
endfunction()
dsavoid_sanitized_twin(core)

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
      if(stage IN_LIST DSAVOID_SANITIZED_STAGES)
        # The test's objects, shared by the test and its sanitized twin.
        add_library(${name}_objects OBJECT ${source})
        set(target ${name}_objects)
        add_executable(${name} $<TARGET_OBJECTS:${name}_objects>)
      else()
        add_executable(${name} ${source})
        set(target ${name})
      endif()
      if(DSAVOID_TEST_OPTIMIZATION AND NOT DSAVOID_SANITIZE)
        target_compile_options(${target} PRIVATE ${DSAVOID_TEST_OPTIMIZATION})
      endif()
      target_include_directories(${target} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
      target_compile_definitions(${target} PRIVATE
        DSAVOID_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
        DSAVOID_BINARY_DIR="${CMAKE_BINARY_DIR}")
      set(test_libs ${ARGN} GTest::gtest GTest::gtest_main GTest::gmock)
      target_link_libraries(${target} PRIVATE ${test_libs})
      if(NOT target STREQUAL name)
        target_link_libraries(${name} PRIVATE ${test_libs})
      endif()
      gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
        PROPERTIES ENVIRONMENT "DSAVOID_BIN=${CMAKE_BINARY_DIR}/bin/dsavoid")
      if(stage IN_LIST DSAVOID_SANITIZED_STAGES)
        set(asan_libs "")
        foreach(l ${ARGN})
          if(TARGET ${l}_asan)
            list(APPEND asan_libs ${l}_asan)
          else()
            list(APPEND asan_libs ${l})
          endif()
        endforeach()
        add_executable(${name}_asan $<TARGET_OBJECTS:${name}_objects>)
        target_link_libraries(${name}_asan PRIVATE ${asan_libs} GTest::gtest
                              GTest::gtest_main GTest::gmock)
        gtest_discover_tests(${name}_asan DISCOVERY_TIMEOUT 120
          TEST_PREFIX "asan/"
          PROPERTIES LABELS sanitized
          ENVIRONMENT "DSAVOID_BIN=${CMAKE_BINARY_DIR}/bin/dsavoid")
      endif()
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
