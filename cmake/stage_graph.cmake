# The stages of dsavoid and the stages each may include: the one declaration,
# read by the build (cmake/stages.cmake) and by the include-direction check
# (cmake/check_includes.cmake). docs/architecture.md explains each stage.
#
# Dependencies point DOWN to the core; data flows the other way round at
# run time: a cloud or depth frame enters through io or sensor, perception
# turns it into envelopes, the library keeps them as obstacles, and the
# core's Modulator turns them into a velocity, which sim and stream
# integrate and plot draws. A stage may include its own headers and those of
# the stages listed after it; nothing else of the project.
#
# Stages not yet written (no sources) are declared so that their place is
# fixed; the build skips them.

set(DSAVOID_STAGES core geometry io perception sensor sim plot library stream
                   cli python)
set(DSAVOID_STAGE_DEPS_core "")
set(DSAVOID_STAGE_DEPS_geometry core)
set(DSAVOID_STAGE_DEPS_io core geometry)
set(DSAVOID_STAGE_DEPS_perception core geometry io)
set(DSAVOID_STAGE_DEPS_sensor core geometry io)
set(DSAVOID_STAGE_DEPS_sim core geometry io)
set(DSAVOID_STAGE_DEPS_plot core geometry io)
set(DSAVOID_STAGE_DEPS_library core geometry io perception sensor)
set(DSAVOID_STAGE_DEPS_stream core geometry io perception sensor sim library
                              plot)
set(DSAVOID_STAGE_DEPS_cli core geometry io perception sensor sim plot library
                           stream)
# The Python module `dsavoid` (src/python, pybind11), like the CLI a leaf.
set(DSAVOID_STAGE_DEPS_python core geometry io perception sensor sim plot
                              library stream)

# Third-party headers that no public header (include/dsavoid/) may include:
# they are slow to compile and would leak into every user of the header.
set(DSAVOID_PRIVATE_THIRD_PARTY pcl CGAL opencv2 ceres vtk boost tbb oneapi
                                embree3 embree4 open3d pybind11 muParser)
