# The fuzz build (scripts/fuzz.sh): clang with libFuzzer, ASan and UBSan,
# the readers only (core, geometry, io, the library entry reader and the
# perception config with its option checks: no PCL, CGAL, OpenCV or Ceres). A project of its own, configured into build-fuzz/,
# so the main build stays untouched.
cmake_minimum_required(VERSION 3.16)
project(dsavoid_fuzz CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz build needs clang (CXX=clang++)")
endif()
get_filename_component(root ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(TBB REQUIRED)
# The CSV writer's shortest digits (src/io/shortest_double.cc): Dragonbox of
# libfmt-dev, header only (FMT_HEADER_ONLY comes with the target).
find_package(fmt REQUIRED)
set(sanitize -fsanitize=address,undefined -fno-sanitize-recover=undefined
             -fno-omit-frame-pointer)
file(GLOB sources ${root}/src/core/*.cc ${root}/src/geometry/*.cc
     ${root}/src/io/*.cc)
list(APPEND sources ${root}/src/library/object_library.cc
     ${root}/src/perception/perception_config.cc
     ${root}/src/perception/perception_options.cc)
add_library(dsavoid_fuzz_readers STATIC ${sources})
target_include_directories(dsavoid_fuzz_readers PUBLIC ${root}/include
                           ${root}/src)
target_link_libraries(dsavoid_fuzz_readers PUBLIC Eigen3::Eigen yaml-cpp
                      nlohmann_json::nlohmann_json TBB::tbb
                      fmt::fmt-header-only)
target_compile_options(dsavoid_fuzz_readers PUBLIC -g -O1 ${sanitize}
                       -fsanitize=fuzzer-no-link)
foreach(target pcd ply off obj scene stream library_entry
        field_csv field_npy classes perception_config)
  add_executable(${target}_fuzz ${root}/tests/fuzz/fuzz_main.cc)
  target_compile_definitions(${target}_fuzz PRIVATE
                             DSAVOID_FUZZ_TARGET="${target}")
  target_link_libraries(${target}_fuzz PRIVATE dsavoid_fuzz_readers)
  target_link_options(${target}_fuzz PRIVATE ${sanitize} -fsanitize=fuzzer)
endforeach()
