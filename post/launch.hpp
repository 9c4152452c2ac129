// Runs post/offdyn_post.py (plots, the HTML report, the RAO check plot) on
// result files. It reads only what a run wrote; nothing of the engine.
#pragma once
#include <iosfwd>
#include <string>
#include <vector>

namespace offdyn {

// The script, in this order: $OFFDYN_POST_SCRIPT; BINDIR/../share/offdyn/
// offdyn_post.py (installed); the source tree's post/offdyn_post.py. The
// interpreter: $OFFDYN_PYTHON, else the python3 CMake found.
std::string post_script_path();
std::string post_python();

// Runs `python script ARGS...` and returns its exit code (0, 2 bad input);
// 2 with a message on `err` when the interpreter or script cannot be run.
int run_post(const std::vector<std::string>& args, std::ostream& err);

}  // namespace offdyn
