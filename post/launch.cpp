// Finds and runs the post-processing script (see launch.hpp).
#include "post/launch.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <ostream>
#include <system_error>

namespace offdyn {

namespace fs = std::filesystem;

std::string post_script_path() {
  if (const char* env = std::getenv("OFFDYN_POST_SCRIPT"); env && *env) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "offdyn" / "offdyn_post.py";
    if (fs::is_regular_file(installed, ec)) return installed.string();
  }
  return OFFDYN_POST_SCRIPT_SOURCE;
}

std::string post_python() {
  if (const char* env = std::getenv("OFFDYN_PYTHON"); env && *env) return env;
  return OFFDYN_PYTHON_DEFAULT;
}

std::string train_script_path() {
  if (const char* env = std::getenv("OFFDYN_TRAIN_SCRIPT"); env && *env) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "offdyn" / "train_surrogate.py";
    if (fs::is_regular_file(installed, ec)) return installed.string();
  }
  return OFFDYN_TRAIN_SCRIPT_SOURCE;
}

int run_post(const std::vector<std::string>& args, std::ostream& err) {
  const std::string script = post_script_path();
  std::error_code ec;
  if (!fs::is_regular_file(script, ec)) {
    err << "offdyn: error: the post-processing script '" << script << "' is missing (set OFFDYN_POST_SCRIPT to "
        << "post/offdyn_post.py of the sources)\n";
    return 2;
  }
  return run_python_script(script, args, err, "the post-processing script");
}

int run_python_script(const std::string& script, const std::vector<std::string>& args, std::ostream& err,
                      const std::string& what) {
  const std::string python = post_python();
  std::error_code ec;
  if (!fs::is_regular_file(script, ec)) {
    err << "offdyn: error: " << what << " '" << script << "' is missing\n";
    return 2;
  }
  std::vector<std::string> argv_s = {python, script};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  err.flush();
  const pid_t pid = fork();
  if (pid < 0) {
    err << "offdyn: error: cannot start '" << python << "'\n";
    return 2;
  }
  if (pid == 0) {
    execvp(argv[0], argv.data());
    _exit(127);  // no interpreter
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
    err << "offdyn: error: cannot run the Python interpreter '" << python << "' (set OFFDYN_PYTHON; on Debian: "
        << "apt-get install python3 python3-matplotlib python3-numpy)\n";
    return 2;
  }
  if (!WIFEXITED(status) || (WEXITSTATUS(status) != 0 && WEXITSTATUS(status) != 2)) {
    err << "offdyn: error: " << what << " failed (" << script << ")\n";
    return 3;
  }
  return WEXITSTATUS(status);
}

}  // namespace offdyn
