# The include check (cmake/StowsimIncludeCheck.cmake) run on a fixture tree
# under include_check/, one case per CTest test:
#   clean        a tree that follows the table: passes, says nothing;
#   violation    core/ includes "sim/scene.h", model/plan/ includes
#                <model/trainer.h>: fails with one file:line line per include
#                and the rule it breaks, and names the two cycles they close
#                (core <-> sim, model <-> model_plan);
#   table_cycle  the project's table plus "core may use sim": fails, naming the
#                cycle in the table.
# Usage: cmake -DCASE=<case> -DSOURCE_ROOT=<project> -P include_check_test.cmake
cmake_minimum_required(VERSION 3.22)
set(fixtures ${CMAKE_CURRENT_LIST_DIR}/include_check)
set(table "")
set(root ${fixtures}/clean)
if(CASE STREQUAL "violation")
  set(root ${fixtures}/violation)
elseif(CASE STREQUAL "table_cycle")
  set(table -DSTOWSIM_MODULE_TABLE=${fixtures}/table_cycle.cmake)
elseif(NOT CASE STREQUAL "clean")
  message(FATAL_ERROR "CASE = '${CASE}', must be clean, violation or table_cycle")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -DSTOWSIM_ROOT=${root} ${table} -P
                        ${SOURCE_ROOT}/cmake/StowsimIncludeCheck.cmake
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)

# expect(<text>...): each text occurs in the check's output.
function(expect)
  foreach(text ${ARGN})
    string(FIND "${out}" "${text}" at)
    if(at EQUAL -1)
      message(FATAL_ERROR "${CASE}: expected \"${text}\" in the output:\n${out}")
    endif()
  endforeach()
endfunction()

if(CASE STREQUAL "clean")
  if(NOT rc EQUAL 0 OR NOT out STREQUAL "")
    message(FATAL_ERROR "clean: expected a silent pass, got exit ${rc}:\n${out}")
  endif()
  return()
endif()
if(rc EQUAL 0)
  message(FATAL_ERROR "${CASE}: expected the check to fail, it passed:\n${out}")
endif()
expect("Include check (DESIGN.md §2) failed:")
if(CASE STREQUAL "violation")
  expect([[core/pod.cc:4: #include "sim/scene.h": core may include only core, DESIGN.md §2]]
         [[model/plan/epoch_plan.h:4: #include <model/trainer.h>: model_plan may include only model_plan, core, DESIGN.md §2]]
         [[the modules include each other in a cycle: core -> sim -> core (core/pod.cc:4: #include "sim/scene.h"; sim/scene.h:3: #include "core/pod.h")]]
         [[the modules include each other in a cycle: model -> model_plan -> model (model/trainer.h:3: #include "model/plan/epoch_plan.h"; model/plan/epoch_plan.h:4: #include <model/trainer.h>)]])
  # Nothing else: the allowed includes (sim -> core, model -> model_plan) pass.
  string(REGEX MATCHALL "may include only" rules "${out}")
  list(LENGTH rules count)
  if(NOT count EQUAL 2)
    message(FATAL_ERROR "violation: expected 2 offending includes, got ${count}:\n${out}")
  endif()
else()
  expect("the table (cmake/StowsimModules.cmake) has a cycle: core -> sim -> core")
endif()
