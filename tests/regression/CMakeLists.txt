# Accuracy regressions against tests/baselines/*.json (scripts/regress.py); run by ctest, so by CI.
add_test(NAME regression_test_box_vo
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_box_vo.sh ${PROJECT_BINARY_DIR}
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(regression_test_box_vo PROPERTIES ENVIRONMENT "CI=1" TIMEOUT 600 LABELS regression)
add_test(NAME regression_test_box_loops
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_box_loops.sh ${PROJECT_BINARY_DIR}
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(regression_test_box_loops PROPERTIES ENVIRONMENT "CI=1" TIMEOUT 900 LABELS regression)
add_test(NAME regression_twin_ablation
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/twin_ablation.sh ${PROJECT_BINARY_DIR}
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(regression_twin_ablation PROPERTIES ENVIRONMENT "CI=1" TIMEOUT 600 LABELS regression SKIP_RETURN_CODE 77)
# The closing issue's targets on the office 5 laps (render, slam, eval: about 3 minutes on 2 cores).
add_test(NAME regression_office_5laps
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/office_5laps.sh ${PROJECT_BINARY_DIR}
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(regression_office_5laps PROPERTIES ENVIRONMENT "CI=1" TIMEOUT 1200 LABELS regression)
# twin_corridors at 640x480 (about a minute on 2 cores): no false loop with the defaults.
add_test(NAME regression_twin_full_size
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/twin_full_size.sh ${PROJECT_BINARY_DIR}
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(regression_twin_full_size PROPERTIES ENVIRONMENT "CI=1" TIMEOUT 600 LABELS regression SKIP_RETURN_CODE 77)
# The lobby at 320x240, 4 spp, render seeds 0 and 1 (about 5 minutes on 2 cores): the appearance
# detector's recall with no false loop, and what the neighbour-guided retries and the island test add.
add_test(NAME regression_lobby_appearance
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lobby_appearance.sh ${PROJECT_BINARY_DIR}
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(regression_lobby_appearance PROPERTIES ENVIRONMENT "CI=1" TIMEOUT 1200 LABELS regression SKIP_RETURN_CODE 77)
