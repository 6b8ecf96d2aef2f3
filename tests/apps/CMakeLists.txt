add_test(NAME cli_errors_and_help
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:strnav> ${CMAKE_SOURCE_DIR})
set_tests_properties(cli_errors_and_help PROPERTIES ENVIRONMENT "STRNAV_DATA_DIR=${STRNAV_DATA_DIR}")
# `strnav sim --record` then Debian's python3-rosbag reads the bag (skipped, exit 77,
# when /usr/bin/python3 cannot import rosbag).
add_test(NAME sim_bag_python
         COMMAND bash -c "set -e; d=$(mktemp -d); trap 'rm -rf $d' EXIT; $<TARGET_FILE:strnav> sim --scenario ${CMAKE_SOURCE_DIR}/data/scenarios/box_room.yaml --duration 0.5 --out $d --record $d/room.bag > /dev/null; /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/sim_bag_check.py $d/room.bag 0.5")
set_tests_properties(sim_bag_python PROPERTIES SKIP_RETURN_CODE 77)
# `strnav eval traj|slam2d` on bad input and on the real data (parts skip without it).
add_test(NAME cli_eval
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/eval_cli_test.sh $<TARGET_FILE:strnav>)
set_tests_properties(cli_eval PROPERTIES ENVIRONMENT "STRNAV_DATA_DIR=${STRNAV_DATA_DIR}")
# The faults of `strnav demo --fault` injected into the demo mission (about half a minute).
add_test(NAME demo_faults COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fault_test.sh $<TARGET_FILE:strnav>)
# docs/cli.md is the --help of every subcommand (scripts/gen-cli-docs.sh STRNAV > docs/cli.md).
add_test(NAME cli_reference_docs
         COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/gen-cli-docs.sh --check
                 ${CMAKE_SOURCE_DIR}/docs/cli.md $<TARGET_FILE:strnav>)
# docs/configuration.md is `strnav config describe` (every config's keys, from their schemas).
add_test(NAME configuration_docs
         COMMAND bash -c "diff <($<TARGET_FILE:strnav> config describe) ${CMAKE_SOURCE_DIR}/docs/configuration.md > /dev/null || { echo 'docs/configuration.md differs from strnav config describe: run build/apps/strnav config describe > docs/configuration.md'; exit 1; }")
# The user's own data: strnav register, strnav localize, Nav2 map YAML (about a minute).
add_test(NAME cli_user_data
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/user_data_test.sh $<TARGET_FILE:strnav>)
set_tests_properties(cli_user_data PROPERTIES ENVIRONMENT "STRNAV_DATA_DIR=${STRNAV_DATA_DIR}")
# The longest tests first (COST orders a run without CTest's timing file: a fresh
# build), so that no minute-long test starts last on an otherwise idle core.
set_tests_properties(cli_user_data PROPERTIES COST 60)
set_tests_properties(demo_faults PROPERTIES COST 20)
set_tests_properties(cli_eval PROPERTIES COST 13)
# The tuner's journal reader (apps/tune_journal.cc).
strnav_add_test(tune_journal_test SOURCES tune_journal_test.cc LIBS strnav_tune_journal)
