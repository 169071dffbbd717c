add_test(NAME package.consumer
         COMMAND bash "${PROJECT_SOURCE_DIR}/tests/package/consumer.sh"
                 "${PROJECT_SOURCE_DIR}" "${PROJECT_BINARY_DIR}/consumer_test")
set_tests_properties(package.consumer PROPERTIES LABELS package TIMEOUT 300)
