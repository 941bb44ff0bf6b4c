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
