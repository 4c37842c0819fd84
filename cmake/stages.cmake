# The stages above the core, built from cmake/stage_graph.cmake (the one
# declaration of the stages and of what each may include). Each stage is one
# library dsavoid_<stage> built from the sources of src/<stage>/, linked to
# the stages it may include that exist; a stage with no sources yet is
# skipped. Third-party libraries are added per stage below, PRIVATE where the
# public headers do not need them.

include(${CMAKE_CURRENT_LIST_DIR}/stage_graph.cmake)

# dsavoid_stage(<name>): the library of stage <name>, if it has sources.
function(dsavoid_stage name)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${name}/*.cc)
  if(NOT sources)
    return()
  endif()
  add_library(dsavoid_${name} ${sources})
  target_include_directories(dsavoid_${name} PUBLIC ${CMAKE_SOURCE_DIR}/include
                             PRIVATE ${CMAKE_SOURCE_DIR}/src)
  foreach(dep ${DSAVOID_STAGE_DEPS_${name}})
    if(TARGET dsavoid_${dep})
      target_link_libraries(dsavoid_${name} PUBLIC dsavoid_${dep})
    endif()
  endforeach()
  target_compile_options(dsavoid_${name} PRIVATE -Wall -Wextra)
endfunction()

# True in <out> if src/<name>/ has sources.
function(dsavoid_stage_has_sources name out)
  file(GLOB sources ${CMAKE_SOURCE_DIR}/src/${name}/*.cc)
  if(sources)
    set(${out} TRUE PARENT_SCOPE)
  else()
    set(${out} FALSE PARENT_SCOPE)
  endif()
endfunction()

find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# TBB: CSV parsing and formatting spread over threads (io), batch field
# evaluation (sim).
find_package(TBB REQUIRED)

# Third-party packages each stage needs, found only if the stage has sources.
foreach(stage ${DSAVOID_STAGES})
  if(stage STREQUAL "core" OR stage STREQUAL "cli" OR stage STREQUAL "python")
    continue()
  endif()
  dsavoid_stage_has_sources(${stage} _has)
  if(NOT _has)
    continue()
  endif()
  if(stage STREQUAL "perception")
    # PCL's VTK needs MPI::MPI_C declared first.
    find_package(MPI COMPONENTS C)
    find_package(PCL 1.10 REQUIRED COMPONENTS common io filters segmentation
                 sample_consensus kdtree search features)
    find_package(Ceres REQUIRED)
    find_package(CGAL REQUIRED)
    # Recognition (recognition.cc): Drost PPF voting of OpenCV's contrib
    # module surface_matching (libopencv-contrib-dev).
    find_package(OpenCV REQUIRED COMPONENTS core surface_matching)
  elseif(stage STREQUAL "sim")
    find_package(PkgConfig REQUIRED)
    pkg_check_modules(MUPARSER REQUIRED IMPORTED_TARGET muparser)
  elseif(stage STREQUAL "plot")
    # videoio: the depth video (plot/depth_video.h, OpenCV's own MJPEG).
    find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
  elseif(stage STREQUAL "sensor")
    # Depth rendering (Embree 3, Debian libembree-dev), ground-truth
    # distances (CGAL AABB trees), depth PNGs (OpenCV imgcodecs).
    find_package(embree 3 REQUIRED)
    find_package(CGAL REQUIRED)
    find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
  endif()
  dsavoid_stage(${stage})
endforeach()

if(TARGET dsavoid_io)
  target_link_libraries(dsavoid_io PUBLIC yaml-cpp nlohmann_json::nlohmann_json)
  target_link_libraries(dsavoid_io PRIVATE TBB::tbb)
  # Dragonbox for the shortest exact CSV numbers (shortest_double.cc),
  # header only: nothing more to load at run time.
  find_package(fmt REQUIRED)
  target_link_libraries(dsavoid_io PRIVATE fmt::fmt-header-only)
endif()
if(TARGET dsavoid_perception)
  target_link_libraries(dsavoid_perception PRIVATE ${PCL_LIBRARIES}
                        Ceres::ceres CGAL::CGAL opencv_core
                        opencv_surface_matching TBB::tbb)
  target_include_directories(dsavoid_perception SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(dsavoid_perception PRIVATE ${PCL_DEFINITIONS})
endif()
if(TARGET dsavoid_sim)
  target_link_libraries(dsavoid_sim PUBLIC PkgConfig::MUPARSER)
  # TBB spreads batch field evaluations over threads (batch_field.cc).
  target_link_libraries(dsavoid_sim PRIVATE TBB::tbb)
endif()
if(TARGET dsavoid_sensor)
  target_link_libraries(dsavoid_sensor PRIVATE embree TBB::tbb CGAL::CGAL
                        ${OpenCV_LIBS})
  target_include_directories(dsavoid_sensor SYSTEM PRIVATE
                             ${OpenCV_INCLUDE_DIRS})
endif()
if(TARGET dsavoid_plot)
  target_link_libraries(dsavoid_plot PRIVATE ${OpenCV_LIBS} opencv_videoio)
  target_include_directories(dsavoid_plot SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
endif()

# The sanitized twins of the stages in DSAVOID_SANITIZED_STAGES (core's is
# made in CMakeLists.txt), now that their third-party links are set.
foreach(stage ${DSAVOID_STAGES})
  if(NOT stage STREQUAL "core")
    dsavoid_sanitized_twin(${stage})
  endif()
endforeach()

# Command-line tool: build/bin/dsavoid-full has every subcommand
# (src/cli/*.cc but launcher.cc), on every stage built; build/bin/dsavoid
# (launcher.cc) runs `field` itself, linked to core, io and sim only, and
# execs dsavoid-full for everything else (see launcher.cc for why).
file(GLOB _cli_sources ${CMAKE_SOURCE_DIR}/src/cli/*.cc)
list(REMOVE_ITEM _cli_sources ${CMAKE_SOURCE_DIR}/src/cli/launcher.cc)
if(_cli_sources)
  find_package(CLI11 REQUIRED)
  set(_cli_deps CLI11::CLI11)
  foreach(dep ${DSAVOID_STAGE_DEPS_cli})
    if(TARGET dsavoid_${dep})
      list(APPEND _cli_deps dsavoid_${dep})
    endif()
  endforeach()
  add_executable(dsavoid-full ${_cli_sources})
  target_include_directories(dsavoid-full PRIVATE ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(dsavoid-full PRIVATE ${_cli_deps})
  target_compile_definitions(dsavoid-full
                             PRIVATE DSAVOID_VERSION="${PROJECT_VERSION}")

  add_executable(dsavoid ${CMAKE_SOURCE_DIR}/src/cli/launcher.cc
                         ${CMAKE_SOURCE_DIR}/src/cli/app.cc
                         ${CMAKE_SOURCE_DIR}/src/cli/field_command.cc)
  target_include_directories(dsavoid PRIVATE ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(dsavoid PRIVATE CLI11::CLI11 dsavoid_io dsavoid_sim)
  target_compile_definitions(dsavoid PRIVATE DSAVOID_VERSION="${PROJECT_VERSION}")
  # Building dsavoid builds the tool it hands commands to.
  add_dependencies(dsavoid dsavoid-full)
endif()

# Tests of each stage: tests/<stage>/*_test.cc, linked to that stage.
function(dsavoid_stage_tests)
  foreach(stage ${DSAVOID_STAGES})
    if(NOT stage STREQUAL "core" AND NOT stage STREQUAL "cli"
       AND NOT stage STREQUAL "python" AND TARGET dsavoid_${stage})
      dsavoid_add_tests(${stage} dsavoid_${stage})
    endif()
  endforeach()
  # The paper's scenes are simulated by the plot stage's scene test.
  if(TARGET paper_scenes_test AND TARGET dsavoid_sim)
    target_link_libraries(paper_scenes_test PRIVATE dsavoid_sim)
  endif()
  # The depth video test reads the AVI back with cv::VideoCapture.
  if(TARGET depth_video_test)
    target_link_libraries(depth_video_test PRIVATE opencv_core opencv_videoio)
    target_include_directories(depth_video_test SYSTEM PRIVATE
                               ${OpenCV_INCLUDE_DIRS})
  endif()
  # The silhouette test checks a private header of the plot stage.
  if(TARGET silhouette_test)
    target_include_directories(silhouette_test PRIVATE ${CMAKE_SOURCE_DIR}/src)
    target_include_directories(silhouette_test SYSTEM PRIVATE
                               ${OpenCV_INCLUDE_DIRS})
  endif()
  if(TARGET dsavoid_perception)
    # Perception tests check private Ceres cost functors
    # (src/perception/*_cost.h) with ceres::GradientChecker.
    file(GLOB _perception_tests ${CMAKE_SOURCE_DIR}/tests/perception/*_test.cc)
    foreach(source ${_perception_tests})
      get_filename_component(name ${source} NAME_WE)
      target_link_libraries(${name} PRIVATE Ceres::ceres)
      target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/src)
    endforeach()
  endif()
  if(TARGET dsavoid)
    # CLI tests run the built binary (path in $DSAVOID_BIN).
    dsavoid_add_tests(cli dsavoid_io dsavoid_core)
    file(GLOB _cli_tests ${CMAKE_SOURCE_DIR}/tests/cli/*_test.cc)
    foreach(source ${_cli_tests})
      get_filename_component(name ${source} NAME_WE)
      add_dependencies(${name} dsavoid)
    endforeach()
  endif()
  if(TARGET dsavoid_library AND DSAVOID_TSAN_TESTS)
    # The world model's two-thread test again under ThreadSanitizer: the
    # test, the world model's sources of the library (they include only
    # core headers and the sensor noise model, src/sensor/sensor_noise.cc)
    # and the core compiled with -fsanitize=thread into one executable.
    file(GLOB _library_sources ${CMAKE_SOURCE_DIR}/src/library/*.cc)
    # Not the world model: the frame composition, the adapter and the object
    # library read files or call perception, which is not rebuilt under TSan;
    # nor the validation (perception, sensor).
    list(FILTER _library_sources EXCLUDE REGEX
         "/(object_pipeline|observation|object_library|library_entry_fit|library_perception|validation|validation_run)\\.cc$")
    add_executable(world_model_concurrency_tsan_test
      ${CMAKE_SOURCE_DIR}/tests/library/world_model_concurrency_test.cc
      ${_library_sources} ${CMAKE_SOURCE_DIR}/src/sensor/sensor_noise.cc
      ${DSAVOID_CORE_SOURCES})
    target_include_directories(world_model_concurrency_tsan_test PRIVATE
      ${CMAKE_SOURCE_DIR}/include ${CMAKE_SOURCE_DIR}/tests)
    target_compile_options(world_model_concurrency_tsan_test PRIVATE
      -fsanitize=thread -O1 -g -fno-omit-frame-pointer)
    target_link_options(world_model_concurrency_tsan_test PRIVATE
      -fsanitize=thread)
    target_link_libraries(world_model_concurrency_tsan_test PRIVATE
      Eigen3::Eigen GTest::gtest GTest::gtest_main)
    add_test(NAME world_model_concurrency_tsan
             COMMAND world_model_concurrency_tsan_test)
    set_tests_properties(world_model_concurrency_tsan PROPERTIES
      ENVIRONMENT "TSAN_OPTIONS=halt_on_error=1 exitcode=66")
  endif()
  # The stage graph holds (see cmake/check_includes.cmake), and the check
  # fails on planted wrong-way includes.
  add_test(NAME include_direction
           COMMAND ${CMAKE_COMMAND} -DDSAVOID_ROOT=${CMAKE_SOURCE_DIR}
                   -P ${CMAKE_SOURCE_DIR}/cmake/check_includes.cmake)
  add_test(NAME include_direction_catches_wrong_way
           COMMAND ${CMAKE_COMMAND}
                   -DDSAVOID_ROOT=${CMAKE_SOURCE_DIR}/tests/include_check/planted
                   -P ${CMAKE_SOURCE_DIR}/cmake/check_includes.cmake)
  set_tests_properties(include_direction_catches_wrong_way PROPERTIES
    PASS_REGULAR_EXPRESSION
    "stage core must not include io.*core includes only Eigen.*stage io must not include sim.*public header must not include pcl.*4 wrong-way")
endfunction()
