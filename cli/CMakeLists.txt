add_library(offdyn_builtin STATIC setup.cpp)
target_link_libraries(offdyn_builtin PUBLIC offdyn_modules offdyn_elements offdyn_solvers offdyn_engine)

add_executable(offdyn main.cpp)
target_link_libraries(offdyn PRIVATE offdyn_builtin offdyn_study offdyn_post CLI11::CLI11)
# Plugins resolve the engine's symbols from liboffdyn_engine.so beside the program.
set_target_properties(offdyn PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
