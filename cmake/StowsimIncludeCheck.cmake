# The include check: every #include of a stowsim header in a module's sources
# and headers must name the module itself or one the table allows
# (cmake/StowsimModules.cmake, DESIGN.md §2), the table must be acyclic, and
# the modules' includes must not form a cycle.
#
# A stowsim header is one whose include path starts with a module folder
# ("core/x.h", "sim/internal/y.h", "model/plan/z.h"), written with quotes or
# angle brackets; every other include (<Eigen/Core>, <torch/torch.h>, ...) is
# third-party and ignored. Only the module folders are checked: apps/, python/,
# tests/, bench/ and tools/ may include everything. Modules of the table whose
# folder is missing are skipped.
#
# Two ways in:
#   include(StowsimIncludeCheck) and stowsim_check_includes(<root>) after the
#   table: fails the configure step (the top-level CMakeLists.txt);
#   cmake -DSTOWSIM_ROOT=<dir> [-DSTOWSIM_MODULE_TABLE=<file>] [-DSTOWSIM_STAMP=<file>]
#         -P cmake/StowsimIncludeCheck.cmake
#   checks the tree under <dir> with the table in <file> (default: the project's),
#   exits non-zero with the same message, and touches <stamp> when it passes
#   (the build-time re-check and the test in tests/cmake/).

if(CMAKE_SCRIPT_MODE_FILE STREQUAL CMAKE_CURRENT_LIST_FILE)
  cmake_minimum_required(VERSION 3.22)  # the project's policies (IN_LIST, ...)
endif()
# The files checked: C and C++ sources and headers (and their .in templates).
set(STOWSIM_INCLUDE_CHECK_EXTENSIONS h hh hpp hxx c cc cpp cxx inc inl ipp)
string(REPLACE ";" "|" STOWSIM_INCLUDE_CHECK_FILES "${STOWSIM_INCLUDE_CHECK_EXTENSIONS}")
set(STOWSIM_INCLUDE_CHECK_FILES "\\.(${STOWSIM_INCLUDE_CHECK_FILES})(\\.in)?$")

# _stowsim_module_of(<path> <out>): the module whose folder is the deepest
# prefix of <path> ("model/plan/x.h" -> model_plan, "model/x.h" -> model), or
# "" when no module folder holds it.
function(_stowsim_module_of path out)
  set(best "")
  set(best_length 0)
  foreach(module ${STOWSIM_CHECKED_MODULES})
    string(REPLACE "_" "/" dir "${module}")
    string(LENGTH "${dir}/" length)
    string(SUBSTRING "${path}" 0 ${length} head)
    if(head STREQUAL "${dir}/" AND length GREATER best_length)
      set(best ${module})
      set(best_length ${length})
    endif()
  endforeach()
  set(${out} "${best}" PARENT_SCOPE)
endfunction()

# _stowsim_find_cycle(<prefix> <out>): a cycle in the graph whose nodes are
# STOWSIM_CHECKED_MODULES and whose edges are <prefix><module> (lists of
# modules), as the list "a;b;a", or "" when it is acyclic. Kahn's algorithm:
# drop the nodes without edges to nodes left until none can go; what is left
# holds a cycle, which a walk along edges to nodes left finds.
function(_stowsim_find_cycle prefix out)
  set(left ${STOWSIM_CHECKED_MODULES})
  set(progress TRUE)
  while(progress)
    set(progress FALSE)
    foreach(module ${left})
      set(blocked FALSE)
      foreach(dep ${${prefix}${module}})
        if(dep IN_LIST left AND NOT dep STREQUAL module)
          set(blocked TRUE)
        endif()
      endforeach()
      if(NOT blocked)
        list(REMOVE_ITEM left ${module})
        set(progress TRUE)
      endif()
    endforeach()
  endwhile()
  if(NOT left)
    set(${out} "" PARENT_SCOPE)
    return()
  endif()
  # Every node left has an edge to another node left: walk until one repeats.
  list(GET left 0 node)
  set(path "")
  while(NOT node IN_LIST path)
    list(APPEND path ${node})
    foreach(dep ${${prefix}${node}})
      if(dep IN_LIST left AND NOT dep STREQUAL node)
        set(node ${dep})
        break()
      endif()
    endforeach()
  endwhile()
  list(FIND path ${node} start)
  list(SUBLIST path ${start} -1 cycle)
  list(APPEND cycle ${node})
  set(${out} "${cycle}" PARENT_SCOPE)
endfunction()

# _stowsim_line_of(<file> <line text> <out>): the 1-based number of the first
# line of <file> that is exactly <line text>.
function(_stowsim_line_of file text out)
  file(READ "${file}" content)
  string(FIND "\n${content}" "\n${text}" position)
  string(SUBSTRING "${content}" 0 ${position} before)
  string(REGEX MATCHALL "\n" newlines "${before}")
  list(LENGTH newlines count)
  math(EXPR line "${count} + 1")
  set(${out} ${line} PARENT_SCOPE)
endfunction()

# stowsim_include_errors(<root> <errors> <waived>): the check's findings under
# <root> with the table in the caller's scope: <errors> one line per problem
# ("" when clean), <waived> the STOWSIM_INCLUDE_WAIVERS entries that matched.
function(stowsim_include_errors root out_errors out_waived)
  set(errors "")
  set(table "the table (cmake/StowsimModules.cmake)")
  # The table itself: known modules only, and acyclic.
  foreach(module ${STOWSIM_CHECKED_MODULES})
    foreach(dep ${STOWSIM_ALLOWED_DEPS_${module}})
      if(NOT dep IN_LIST STOWSIM_CHECKED_MODULES)
        string(APPEND errors "  STOWSIM_ALLOWED_DEPS_${module} names ${dep}, which has no "
               "STOWSIM_ALLOWED_DEPS_${dep} line in ${table}\n")
      endif()
    endforeach()
  endforeach()
  _stowsim_find_cycle(STOWSIM_ALLOWED_DEPS_ cycle)
  if(cycle)
    string(REPLACE ";" " -> " cycle "${cycle}")
    string(APPEND errors "  ${table} has a cycle: ${cycle}; DESIGN.md §2 allows one "
           "direction only\n")
  endif()

  set(waivers ${STOWSIM_INCLUDE_WAIVERS})
  set(waived "")
  foreach(module ${STOWSIM_CHECKED_MODULES})
    set(STOWSIM_INCLUDES_${module} "")
  endforeach()
  set(present "")
  foreach(module ${STOWSIM_CHECKED_MODULES})
    string(REPLACE "_" "/" dir "${module}")
    if(NOT IS_DIRECTORY "${root}/${dir}")
      continue()
    endif()
    list(APPEND present ${module})
    set(allowed ${module} ${STOWSIM_ALLOWED_DEPS_${module}})
    string(REPLACE ";" ", " allowed_text "${allowed}")
    file(GLOB_RECURSE files RELATIVE "${root}" "${root}/${dir}/*")
    list(SORT files)
    foreach(file ${files})
      if(NOT file MATCHES "${STOWSIM_INCLUDE_CHECK_FILES}")
        continue()
      endif()
      _stowsim_module_of("${file}" owner)
      if(NOT owner STREQUAL module)
        continue()  # a nested module's file (model/plan/ inside model/)
      endif()
      file(STRINGS "${root}/${file}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*[\"<]")
      foreach(text ${lines})
        if(NOT text MATCHES "#[ \t]*include[ \t]*[\"<]([^\">]+)[\">]")
          continue()
        endif()
        set(header "${CMAKE_MATCH_1}")
        _stowsim_module_of("${header}" dep)
        if(dep STREQUAL "" OR dep STREQUAL module)
          continue()
        endif()
        if(NOT dep IN_LIST STOWSIM_INCLUDES_${module})
          list(APPEND STOWSIM_INCLUDES_${module} ${dep})
          set(example_${module}_${dep} "${file}" "${text}")  # the first such include
        endif()
        if(dep IN_LIST allowed)
          continue()
        endif()
        if("${file} -> ${header}" IN_LIST waivers)
          list(APPEND waived "${file} -> ${header}")
          continue()
        endif()
        _stowsim_line_of("${root}/${file}" "${text}" line)
        string(STRIP "${text}" directive)
        string(APPEND errors "  ${file}:${line}: ${directive}: ${module} may include only "
               "${allowed_text}, DESIGN.md §2\n")
      endforeach()
    endforeach()
  endforeach()

  # The includes themselves (waived ones too) must not go round in a circle.
  # Each cycle is named with one include per step; then the step the table
  # does not allow is dropped and the search goes on, so every cycle that a
  # bad include closes is reported once.
  while(TRUE)
    _stowsim_find_cycle(STOWSIM_INCLUDES_ cycle)
    if(NOT cycle)
      break()
    endif()
    string(REPLACE ";" " -> " cycle_text "${cycle}")
    set(steps "")
    set(drop "")
    list(LENGTH cycle length)
    math(EXPR last "${length} - 2")
    foreach(i RANGE 0 ${last})
      math(EXPR j "${i} + 1")
      list(GET cycle ${i} from)
      list(GET cycle ${j} to)
      list(GET example_${from}_${to} 0 file)
      list(GET example_${from}_${to} 1 text)
      _stowsim_line_of("${root}/${file}" "${text}" line)
      string(STRIP "${text}" directive)
      list(APPEND steps "${file}:${line}: ${directive}")
      if(NOT drop AND NOT to IN_LIST STOWSIM_ALLOWED_DEPS_${from})
        set(drop ${from} ${to})
      endif()
    endforeach()
    if(NOT drop)  # every step allowed: the table's own cycle, reported above
      list(GET cycle 0 1 drop)
    endif()
    list(GET drop 0 from)
    list(GET drop 1 to)
    list(REMOVE_ITEM STOWSIM_INCLUDES_${from} ${to})
    string(REPLACE ";" "; " steps "${steps}")
    string(APPEND errors "  the modules include each other in a cycle: ${cycle_text} (${steps})\n")
  endwhile()
  # A waiver is for an include that is still there; drop it once the code moved.
  foreach(waiver ${waivers})
    if(waiver IN_LIST waived)
      continue()
    endif()
    _stowsim_module_of("${waiver}" module)
    if(module IN_LIST present)
      string(APPEND errors "  STOWSIM_INCLUDE_WAIVERS lists \"${waiver}\", which is not "
             "a disallowed include (any more): remove it from ${table}\n")
    endif()
  endforeach()
  set(${out_errors} "${errors}" PARENT_SCOPE)
  set(${out_waived} "${waived}" PARENT_SCOPE)
endfunction()

# The message that fails the check.
function(_stowsim_include_failure errors)
  message(FATAL_ERROR "Include check (DESIGN.md §2) failed:\n${errors}"
          "An arrow that points the other way is a design bug: move the code, don't add "
          "the dependency. The table: cmake/StowsimModules.cmake.")
endfunction()

# stowsim_check_includes(<root>): fails the configure step on any finding,
# and lists the waived includes.
function(stowsim_check_includes root)
  stowsim_include_errors("${root}" errors waived)
  if(errors)
    _stowsim_include_failure("${errors}")
  endif()
  list(LENGTH waived count)
  if(count GREATER 0)
    string(REPLACE ";" ", " waived "${waived}")
    message(STATUS "Include check: ${count} waived includes (STOWSIM_INCLUDE_WAIVERS): ${waived}")
  endif()
endfunction()

# stowsim_include_check_target(<root>): the target stowsim_include_check (part
# of `all`) runs the check again whenever a file in a module folder changes, so
# an include added after the last configure fails the build rather than waiting
# for the next configure.
function(stowsim_include_check_target root)
  set(files "")
  foreach(module ${STOWSIM_CHECKED_MODULES})
    string(REPLACE "_" "/" dir "${module}")
    if(IS_DIRECTORY "${root}/${dir}")
      # CONFIGURE_DEPENDS: a file added or removed re-runs the configure step
      # (and so the check) before the build, and never leaves a stale DEPENDS.
      set(patterns "")
      foreach(extension ${STOWSIM_INCLUDE_CHECK_EXTENSIONS})
        list(APPEND patterns "${root}/${dir}/*.${extension}" "${root}/${dir}/*.${extension}.in")
      endforeach()
      file(GLOB_RECURSE module_files CONFIGURE_DEPENDS ${patterns})
      list(APPEND files ${module_files})
    endif()
  endforeach()
  list(REMOVE_DUPLICATES files)
  set(stamp ${CMAKE_BINARY_DIR}/stowsim_include_check.stamp)
  add_custom_command(
    OUTPUT ${stamp}
    COMMAND ${CMAKE_COMMAND} -DSTOWSIM_ROOT=${root} -DSTOWSIM_STAMP=${stamp} -P
            ${CMAKE_CURRENT_FUNCTION_LIST_FILE}
    DEPENDS ${files} ${CMAKE_CURRENT_FUNCTION_LIST_FILE}
            ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/StowsimModules.cmake
    COMMENT "Checking the modules' includes against DESIGN.md §2"
    VERBATIM)
  add_custom_target(stowsim_include_check ALL DEPENDS ${stamp})
endfunction()

if(CMAKE_SCRIPT_MODE_FILE STREQUAL CMAKE_CURRENT_LIST_FILE)
  if(NOT STOWSIM_ROOT)
    message(FATAL_ERROR "usage: cmake -DSTOWSIM_ROOT=<dir> [-DSTOWSIM_MODULE_TABLE=<file>] "
            "[-DSTOWSIM_STAMP=<file>] -P ${CMAKE_CURRENT_LIST_FILE}")
  endif()
  if(NOT STOWSIM_MODULE_TABLE)
    set(STOWSIM_MODULE_TABLE ${CMAKE_CURRENT_LIST_DIR}/StowsimModules.cmake)
  endif()
  include(${STOWSIM_MODULE_TABLE})
  stowsim_include_errors("${STOWSIM_ROOT}" errors waived)
  if(errors)
    _stowsim_include_failure("${errors}")
  endif()
  if(STOWSIM_STAMP)
    file(TOUCH "${STOWSIM_STAMP}")
  endif()
endif()
