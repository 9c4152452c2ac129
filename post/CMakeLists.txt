# post/: plots and the HTML report of finished runs. The work is done by
# offdyn_post.py (matplotlib, Debian's python3-matplotlib); this library only
# finds the interpreter and the script and runs them.
# Debian's packages live under /usr/bin/python3; prefer it over a python3
# earlier on PATH (pyenv, venv) that may lack python3-matplotlib.
find_program(OFFDYN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(OFFDYN_PYTHON NAMES python3)
if(NOT OFFDYN_PYTHON)
  set(OFFDYN_PYTHON python3)
endif()
add_library(offdyn_post STATIC launch.cpp)
target_include_directories(offdyn_post PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(offdyn_post PRIVATE
  OFFDYN_PYTHON_DEFAULT="${OFFDYN_PYTHON}"
  OFFDYN_POST_SCRIPT_SOURCE="${CMAKE_CURRENT_SOURCE_DIR}/offdyn_post.py"
  OFFDYN_TRAIN_SCRIPT_SOURCE="${PROJECT_SOURCE_DIR}/scripts/train_surrogate.py")
install(PROGRAMS offdyn_post.py ${PROJECT_SOURCE_DIR}/scripts/train_surrogate.py DESTINATION share/offdyn)
