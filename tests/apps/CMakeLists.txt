add_test(NAME cli_errors_and_help
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:strnav> ${CMAKE_SOURCE_DIR})
set_tests_properties(cli_errors_and_help PROPERTIES ENVIRONMENT "STRNAV_DATA_DIR=${STRNAV_DATA_DIR}")
