add_test(NAME cli_errors_and_help
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:strnav>)
