# The include check of cmake/StowsimIncludeCheck.cmake on the fixture trees in
# include_check/ (include_check_test.cmake says what each case expects). Fast,
# no build needed, so not labelled.
foreach(case clean violation table_cycle)
  add_test(NAME cmake_include_check_${case}
           COMMAND ${CMAKE_COMMAND} -DCASE=${case} -DSOURCE_ROOT=${PROJECT_SOURCE_DIR} -P
                   ${CMAKE_CURRENT_SOURCE_DIR}/include_check_test.cmake)
endforeach()
