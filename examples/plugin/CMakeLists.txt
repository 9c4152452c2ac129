# Example of an element plugin. Inside the offdyn tree it builds against the
# engine target; out of tree, point OFFDYN_SOURCE_DIR at the sources and
# OFFDYN_BUILD_DIR at a build holding liboffdyn_engine.so:
#   cmake -S examples/plugin -B build-plugin -DOFFDYN_SOURCE_DIR=$PWD -DOFFDYN_BUILD_DIR=$PWD/build
cmake_minimum_required(VERSION 3.22)
if(NOT TARGET offdyn_engine)
  project(offdyn_example_plugin LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 20)
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
  find_package(nlohmann_json REQUIRED)
  find_library(OFFDYN_ENGINE_LIB offdyn_engine PATHS ${OFFDYN_BUILD_DIR}/engine REQUIRED)
  add_library(offdyn_engine SHARED IMPORTED)
  set_target_properties(offdyn_engine PROPERTIES IMPORTED_LOCATION ${OFFDYN_ENGINE_LIB}
    INTERFACE_INCLUDE_DIRECTORIES ${OFFDYN_SOURCE_DIR})
  target_link_libraries(offdyn_engine INTERFACE Eigen3::Eigen nlohmann_json::nlohmann_json)
endif()
add_library(offdyn_example_plugin MODULE linear_drag.cpp)
target_link_libraries(offdyn_example_plugin PRIVATE offdyn_engine)
set_target_properties(offdyn_example_plugin PROPERTIES CXX_VISIBILITY_PRESET hidden)
