// The MPI dispatcher (`mpirun -n K offdyn sweep ...`): rank 0 checks the
// study, hands out one case at a time to whichever rank asks next (the
// largest first), and writes the table; ranks 1..K-1 run the cases in their
// own process, as the local pool's children do. The results are written by
// the rank that ran the case into the shared output folder, or with
// --gather sent to rank 0, which writes them. Either way rank 0 writes the
// table from the case folders, so it is the local pool's table.
#include "study/sweep.hpp"

#ifdef OFFDYN_WITH_MPI
#include <mpi.h>
#include <map>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

#include "engine/runner.hpp"
#include "engine/stages.hpp"

namespace offdyn::study {
namespace fs = std::filesystem;
namespace {

enum Tag { kWork = 1, kStop = 2, kDone = 3, kData = 4 };

bool launched_by_mpirun() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

void send_text(const std::string& s, int to, int tag) {
  MPI_Send(s.data(), int(s.size()), MPI_BYTE, to, tag, MPI_COMM_WORLD);
}

// Waits (without spinning on a shared core) for a message and receives it whole.
std::string recv_text(int from, int tag, MPI_Status& st) {
  int flag = 0;
  while (MPI_Iprobe(from, tag, MPI_COMM_WORLD, &flag, &st), !flag) usleep(1000);
  int n = 0;
  MPI_Get_count(&st, MPI_BYTE, &n);
  std::string s(std::size_t(n), '\0');
  MPI_Recv(s.data(), n, MPI_BYTE, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return s;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

json case_message(const Case& c, const fs::path& dir) {
  return {{"label", c.label}, {"case", c.case_name}, {"values", c.values}, {"patch", c.patch}, {"dir", dir.string()}};
}

// A rank other than 0: serves cases until rank 0 says stop.
void serve(const Registry& reg, const SceneFile& scene, bool gather, int rank) {
  int served = 0;
  while (true) {
    MPI_Status st;
    const std::string msg = recv_text(0, MPI_ANY_TAG, st);
    if (st.MPI_TAG == kStop) break;
    const json w = json::parse(msg);
    Case c;
    c.label = w["label"], c.case_name = w["case"], c.patch = w["patch"];
    for (const auto& v : w["values"]) c.values.push_back(v);
    // With --gather the run goes to a folder of this machine, then to rank 0.
    const fs::path dir = gather ? fs::temp_directory_path() / ("offdyn-sweep-" + std::to_string(getpid()) + "-" +
                                                               std::to_string(served++))
                                : fs::path(w["dir"].get<std::string>());
    if (gather) write_case_start(dir, c);
    const auto t0 = std::chrono::steady_clock::now();
    const int rc = run_case_here(reg, scene, c, dir);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    json head = {{"label", c.label}, {"exit_code", rc}, {"wall_s", wall}, {"rank", rank}};
    std::string payload;
    if (gather) {
      json files = json::array();
      std::error_code ec;
      for (const auto& e : fs::directory_iterator(dir, ec)) {
        if (!e.is_regular_file() || e.path().filename() == "case.json") continue;
        const std::string data = slurp(e.path());
        files.push_back({{"name", e.path().filename().string()}, {"size", data.size()}});
        payload += data;
      }
      head["files"] = files;
      fs::remove_all(dir, ec);
    }
    send_text(head.dump(), 0, kDone);
    if (gather) send_text(payload, 0, kData);
  }
}

class MpiDispatcher : public Dispatcher {
 public:
  MpiDispatcher(const Registry& reg, const SceneFile& scene, int size, bool gather)
      : reg_(reg), scene_(scene), size_(size), gather_(gather) {}
  ~MpiDispatcher() override {
    for (int r = 1; r < size_; ++r) send_text("", r, kStop);
    MPI_Finalize();
  }
  int workers() const override { return std::max(1, size_ - 1); }

  bool run(const std::vector<Case>& cases, const std::vector<std::size_t>& todo, const fs::path& out_dir) override {
    if (size_ == 1) return run_here(cases, todo, out_dir);
    std::size_t next = 0;
    int busy = 0;
    std::map<int, std::size_t> at;  // rank -> case index
    auto hand_out = [&](int rank) {
      const Case& c = cases[todo[next++]];
      write_case_start(out_dir / c.label, c);
      send_text(case_message(c, out_dir / c.label).dump(), rank, kWork);
      at[rank] = todo[next - 1];
      ++busy;
      if (progress()) progress()->started(c.label);
    };
    for (int r = 1; r < size_ && next < todo.size(); ++r) hand_out(r);
    while (busy > 0) {
      MPI_Status st;
      const json head = json::parse(recv_text(MPI_ANY_SOURCE, kDone, st));
      const int rank = st.MPI_SOURCE;
      --busy;
      const Case& c = cases[at[rank]];
      const fs::path dir = out_dir / c.label;
      if (gather_) {
        MPI_Status ds;
        const std::string data = recv_text(rank, kData, ds);
        std::size_t off = 0;
        for (const auto& f : head["files"]) {
          const std::size_t n = f["size"];
          std::ofstream(dir / f["name"].get<std::string>(), std::ios::binary).write(data.data() + off, std::streamsize(n));
          off += n;
        }
      }
      write_case_result(dir, head["exit_code"], head["wall_s"]);
      if (progress()) progress()->finished(c.label, read_case(dir, c).status, head["wall_s"]);
      if (next < todo.size() && !stop_requested()) hand_out(rank);
    }
    return !stop_requested();
  }

 private:
  // One rank: rank 0 runs the cases itself, one after another.
  bool run_here(const std::vector<Case>& cases, const std::vector<std::size_t>& todo, const fs::path& out_dir) {
    for (std::size_t i : todo) {
      if (stop_requested()) break;
      const Case& c = cases[i];
      const auto dir = out_dir / c.label;
      write_case_start(dir, c);
      const auto t0 = std::chrono::steady_clock::now();
      const int rc = run_case_here(reg_, scene_, c, dir);
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      write_case_result(dir, rc, wall);
      if (progress()) progress()->finished(c.label, read_case(dir, c).status, wall);
    }
    return !stop_requested();
  }

  const Registry& reg_;
  const SceneFile& scene_;
  int size_;
  bool gather_;
};

}  // namespace

bool built_with_mpi() { return true; }

std::unique_ptr<Dispatcher> mpi_dispatcher(const Registry& reg, const SceneFile& scene, bool gather, bool& worker_exit) {
  worker_exit = false;
  if (!launched_by_mpirun()) return nullptr;
  MPI_Init(nullptr, nullptr);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (rank != 0) {
    serve(reg, scene, gather, rank);
    MPI_Finalize();
    worker_exit = true;
    return nullptr;
  }
  return std::make_unique<MpiDispatcher>(reg, scene, size, gather);
}

}  // namespace offdyn::study

#else  // built without MPI: every study runs on the local pool

namespace offdyn::study {
bool built_with_mpi() { return false; }
std::unique_ptr<Dispatcher> mpi_dispatcher(const Registry&, const SceneFile&, bool, bool& worker_exit) {
  worker_exit = false;
  return nullptr;
}
}  // namespace offdyn::study

#endif
