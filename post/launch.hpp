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

// scripts/train_surrogate.py (`offdyn surrogate train`), found as the post
// script is: $OFFDYN_TRAIN_SCRIPT; BINDIR/../share/offdyn/train_surrogate.py;
// the source tree's scripts/train_surrogate.py.
std::string train_script_path();
// Runs `python script ARGS...` (stdout and stderr inherited): its exit code
// (0, 2 bad input, 3 failed); 2 with a message on `err` when the interpreter
// or the script cannot be run, 3 when it crashed. `what` names it in messages.
int run_python_script(const std::string& script, const std::vector<std::string>& args, std::ostream& err,
                      const std::string& what);

}  // namespace offdyn
