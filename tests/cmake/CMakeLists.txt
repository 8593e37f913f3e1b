# The include check of cmake/StowsimIncludeCheck.cmake on the fixture trees in
# include_check/ (include_check_test.cmake says what each case expects). Fast,
# no build needed, so not labelled.
foreach(case clean violation table_cycle)
  add_test(NAME cmake_include_check_${case}
           COMMAND ${CMAKE_COMMAND} -DCASE=${case} -DSOURCE_ROOT=${PROJECT_SOURCE_DIR} -P
                   ${CMAKE_CURRENT_SOURCE_DIR}/include_check_test.cmake)
endforeach()

# No library or program function over 120 lines (issue 36; a pybind11 binding
# table excepted): scripts/function_lengths.py's rough brace matching, the
# measure the rule was stated in. Fails naming the longest functions.
if(Python3_Interpreter_FOUND)
  add_test(NAME function_length_limit
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/function_lengths.py --top 5)
endif()
