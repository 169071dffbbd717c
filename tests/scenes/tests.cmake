# The JSON scene format of sphfem-run: reader/writer tests (doctest) and the plot
# scripts on synthetic data.
find_package(nlohmann_json 3 REQUIRED)
add_executable(test_scenes_json "${CMAKE_CURRENT_LIST_DIR}/scene_json.cpp")
target_link_libraries(test_scenes_json PRIVATE sphfem_test_main nlohmann_json::nlohmann_json)
add_test(NAME scenes.json COMMAND test_scenes_json)
set_tests_properties(scenes.json PROPERTIES LABELS scenes TIMEOUT 120)

# scripts/plot_run.py and scripts/compare_paper.py on synthetic runs with known numbers.
add_test(NAME scenes.plot_scripts
         COMMAND /usr/bin/python3 "${CMAKE_CURRENT_LIST_DIR}/check_plot_scripts.py"
                 "${PROJECT_SOURCE_DIR}" "${PROJECT_BINARY_DIR}/scenes_plot_scripts")
set_tests_properties(scenes.plot_scripts PROPERTIES LABELS scenes TIMEOUT 120)
