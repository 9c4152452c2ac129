// The local pool: each case in a child process of its own (fork), at most
// `jobs` at a time. A case that crashes takes only its own process down; a
// Ctrl-C reaches the children (same process group) and each ends its run
// cleanly (status interrupted, results kept), while no new case starts.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <thread>

#include "engine/stages.hpp"
#include "study/sweep.hpp"

namespace offdyn::study {
namespace {

using Clock = std::chrono::steady_clock;

class LocalPool : public Dispatcher {
 public:
  LocalPool(const Registry& reg, const SceneFile& scene, int jobs) : reg_(reg), scene_(scene), jobs_(jobs) {
    if (jobs_ <= 0) jobs_ = std::max(1u, std::thread::hardware_concurrency());
  }
  int workers() const override { return jobs_; }

  bool run(const std::vector<Case>& cases, const std::vector<std::size_t>& todo,
           const std::filesystem::path& out_dir) override {
    struct Running {
      std::size_t index;
      Clock::time_point start;
    };
    std::map<pid_t, Running> running;
    std::size_t next = 0;
    bool forwarded = false;
    while (next < todo.size() || !running.empty()) {
      // A stop sent to this process alone (kill, not the terminal's Ctrl-C) is passed on once.
      if (stop_requested() && !forwarded) {
        for (const auto& [p, r] : running) kill(p, SIGTERM);
        forwarded = true;
      }
      while (!stop_requested() && int(running.size()) < jobs_ && next < todo.size()) {
        const Case& c = cases[todo[next++]];
        const auto dir = out_dir / c.label;
        write_case_start(dir, c);
        std::cout.flush(), std::cerr.flush(), std::fflush(nullptr);
        const pid_t pid = fork();
        if (pid == 0) _exit(run_case_here(reg_, scene_, c, dir));
        if (pid < 0) {
          write_case_result(dir, 3, 0, std::string("cannot start a process: ") + std::strerror(errno));
          if (progress()) progress()->finished(c.label, "failed", 0);
          continue;
        }
        running[pid] = {todo[next - 1], Clock::now()};
        if (progress()) progress()->started(c.label);
      }
      if (running.empty()) break;
      int status = 0;
      const pid_t pid = waitpid(-1, &status, 0);
      if (pid < 0) {
        if (errno != EINTR) break;
        continue;
      }
      const auto it = running.find(pid);
      if (it == running.end()) continue;
      const Case& c = cases[it->second.index];
      const double wall = std::chrono::duration<double>(Clock::now() - it->second.start).count();
      running.erase(it);
      std::string crash;
      int code = 3;
      if (WIFEXITED(status)) code = WEXITSTATUS(status);
      else if (WIFSIGNALED(status))
        crash = std::string("the run was killed by signal ") + std::to_string(WTERMSIG(status)) + " (" +
                strsignal(WTERMSIG(status)) + ")", code = 128 + WTERMSIG(status);
      const auto dir = out_dir / c.label;
      write_case_result(dir, code, wall, crash);
      if (progress()) progress()->finished(c.label, read_case(dir, c).status, wall);
    }
    return !stop_requested();
  }

 private:
  const Registry& reg_;
  const SceneFile& scene_;
  int jobs_;
};

}  // namespace

std::unique_ptr<Dispatcher> local_pool(const Registry& reg, const SceneFile& scene, int jobs) {
  return std::make_unique<LocalPool>(reg, scene, jobs);
}

}  // namespace offdyn::study
