# sphfem-run reads JSON scenes (scene_json.hpp) with nlohmann-json, which the
# library itself never needs. The program target comes from examples/CMakeLists.txt
# once examples/sphfem-run/main.cpp exists.
if(TARGET sphfem-run)
  find_package(nlohmann_json 3 REQUIRED)
  target_link_libraries(sphfem-run PRIVATE nlohmann_json::nlohmann_json)
endif()
