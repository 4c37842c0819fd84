# Stages above the core. Each stage is one library built from the sources of
# its folder; a stage with no sources yet is skipped. Data flows one way:
# io -> perception -> library -> core; sim and cli sit on top.

function(dsavoid_stage name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${name}/*.cc)
  if(sources)
    add_library(dsavoid_${name} ${sources})
    target_include_directories(dsavoid_${name} PUBLIC ${CMAKE_SOURCE_DIR}/include
                               PRIVATE ${CMAKE_SOURCE_DIR}/src)
    target_link_libraries(dsavoid_${name} PUBLIC ${ARG_DEPS})
    target_compile_options(dsavoid_${name} PRIVATE -Wall -Wextra)
  endif()
endfunction()

find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# TBB: CSV parsing and formatting spread over threads (io), batch field
# evaluation (sim).
find_package(TBB REQUIRED)
dsavoid_stage(io DEPS dsavoid_core yaml-cpp nlohmann_json::nlohmann_json)
target_link_libraries(dsavoid_io PRIVATE TBB::tbb)

# Perception: PCL (its VTK needs MPI::MPI_C declared first), Ceres, CGAL.
file(GLOB _perception_sources ${CMAKE_SOURCE_DIR}/src/perception/*.cc)
if(_perception_sources)
  find_package(MPI COMPONENTS C)
  find_package(PCL 1.10 REQUIRED COMPONENTS common io filters segmentation
               sample_consensus kdtree search features)
  find_package(Ceres REQUIRED)
  find_package(CGAL REQUIRED)
  dsavoid_stage(perception DEPS dsavoid_io dsavoid_core)
  target_link_libraries(dsavoid_perception PRIVATE ${PCL_LIBRARIES}
                        Ceres::ceres CGAL::CGAL)
  target_include_directories(dsavoid_perception SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(dsavoid_perception PRIVATE ${PCL_DEFINITIONS})
endif()

# Simulation: nominal dynamical systems, integration, Algorithm 1.
file(GLOB _sim_sources ${CMAKE_SOURCE_DIR}/src/sim/*.cc)
if(_sim_sources)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(MUPARSER REQUIRED IMPORTED_TARGET muparser)
  dsavoid_stage(sim DEPS dsavoid_io dsavoid_core PkgConfig::MUPARSER)
  # TBB spreads batch field evaluations over threads (batch_field.cc).
  target_link_libraries(dsavoid_sim PRIVATE TBB::tbb)
endif()

# Plot: figures rendered with OpenCV (kept out of the public headers).
file(GLOB _plot_sources ${CMAKE_SOURCE_DIR}/src/plot/*.cc)
if(_plot_sources)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
  dsavoid_stage(plot DEPS dsavoid_io dsavoid_core)
  target_link_libraries(dsavoid_plot PRIVATE ${OpenCV_LIBS})
  target_include_directories(dsavoid_plot SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
endif()

# Command-line tool build/bin/dsavoid: src/cli/*.cc.
file(GLOB _cli_sources ${CMAKE_SOURCE_DIR}/src/cli/*.cc)
if(_cli_sources)
  find_package(CLI11 REQUIRED)
  set(_cli_deps dsavoid_io dsavoid_core CLI11::CLI11)
  foreach(stage perception sim plot)
    if(TARGET dsavoid_${stage})
      list(APPEND _cli_deps dsavoid_${stage})
    endif()
  endforeach()
  add_executable(dsavoid ${_cli_sources})
  target_include_directories(dsavoid PRIVATE ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(dsavoid PRIVATE ${_cli_deps})
  target_compile_definitions(dsavoid PRIVATE DSAVOID_VERSION="${PROJECT_VERSION}")
endif()

# Tests of each stage: tests/<stage>/*_test.cc, linked to that stage.
function(dsavoid_stage_tests)
  foreach(stage io perception sim plot)
    if(TARGET dsavoid_${stage})
      dsavoid_add_tests(${stage} dsavoid_${stage})
    endif()
  endforeach()
  # The paper's scenes are simulated by the plot stage's scene test.
  if(TARGET paper_scenes_test AND TARGET dsavoid_sim)
    target_link_libraries(paper_scenes_test PRIVATE dsavoid_sim)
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
endfunction()
