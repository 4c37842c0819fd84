# Include-direction check: fails (non-zero exit, one line per offence) when a
# file of a stage includes a project header of a stage it may not depend on
# (cmake/stage_graph.cmake), when the core includes a third-party header
# other than Eigen, or when a public header includes a heavy third-party
# header (DSAVOID_PRIVATE_THIRD_PARTY).
#
#   cmake -DDSAVOID_ROOT=<tree> -P cmake/check_includes.cmake
#
# Scans <tree>/src/<stage>/ and <tree>/include/dsavoid/<stage>/. Project
# includes are recognised in both spellings: "dsavoid/<stage>/x.h" (public)
# and "<stage>/x.h" (private headers next to the sources, src/ on the path).
# Run by ctest (test include_direction); a planted wrong-way include in
# tests/include_check/ is the test that the check can fail.

if(NOT DEFINED DSAVOID_ROOT)
  message(FATAL_ERROR "check_includes: pass -DDSAVOID_ROOT=<source tree>")
endif()
include(${CMAKE_CURRENT_LIST_DIR}/stage_graph.cmake)

set(_offences 0)
set(_files_checked 0)
foreach(stage ${DSAVOID_STAGES})
  set(_allowed ${stage} ${DSAVOID_STAGE_DEPS_${stage}})
  foreach(kind src include)
    if(kind STREQUAL "src")
      set(_dir ${DSAVOID_ROOT}/src/${stage})
    else()
      set(_dir ${DSAVOID_ROOT}/include/dsavoid/${stage})
    endif()
    if(NOT IS_DIRECTORY ${_dir})
      continue()
    endif()
    file(GLOB_RECURSE _files ${_dir}/*.h ${_dir}/*.cc ${_dir}/*.cpp)
    foreach(file ${_files})
      math(EXPR _files_checked "${_files_checked} + 1")
      file(RELATIVE_PATH _rel ${DSAVOID_ROOT} ${file})
      file(STRINGS ${file} _lines REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]")
      foreach(line ${_lines})
        if(line MATCHES "#[ \t]*include[ \t]*\"(dsavoid/)?([A-Za-z_]+)/[^\"]*\"")
          set(_target ${CMAKE_MATCH_2})
          list(FIND DSAVOID_STAGES ${_target} _is_stage)
          list(FIND _allowed ${_target} _ok)
          if(_is_stage GREATER -1 AND _ok EQUAL -1)
            string(REPLACE ";" ", " _list "${_allowed}")
            message("${_rel}: stage ${stage} must not include ${_target}: "
                    "${line} (allowed: ${_list}; cmake/stage_graph.cmake)")
            math(EXPR _offences "${_offences} + 1")
          endif()
        elseif(line MATCHES "#[ \t]*include[ \t]*<([A-Za-z0-9_+-]+)[/.>]")
          set(_lib ${CMAKE_MATCH_1})
          # <name> without a slash or dot is a standard header.
          if(line MATCHES "<[A-Za-z0-9_+-]+>")
            continue()
          endif()
          if(stage STREQUAL "core" AND NOT _lib STREQUAL "Eigen")
            message("${_rel}: the core includes only Eigen and the standard "
                    "library: ${line}")
            math(EXPR _offences "${_offences} + 1")
          elseif(kind STREQUAL "include")
            list(FIND DSAVOID_PRIVATE_THIRD_PARTY ${_lib} _heavy)
            if(_heavy GREATER -1)
              message("${_rel}: a public header must not include ${_lib} "
                      "(keep it in the sources): ${line}")
              math(EXPR _offences "${_offences} + 1")
            endif()
          endif()
        endif()
      endforeach()
    endforeach()
  endforeach()
endforeach()

if(_files_checked EQUAL 0)
  message(FATAL_ERROR "check_includes: no sources under ${DSAVOID_ROOT}")
endif()
if(_offences GREATER 0)
  message(FATAL_ERROR "check_includes: ${_offences} wrong-way include(s) in "
                      "${_files_checked} files")
endif()
message(STATUS "check_includes: ${_files_checked} files, every include goes "
               "down the stage graph")
