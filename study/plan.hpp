// Checking a study before any case runs, and the helpers both commands share.
#pragma once
#include <iosfwd>

#include "study/sweep.hpp"

namespace offdyn::study {

// Compiles every case (every problem reported, on `err`, labelled by case)
// and estimates its cost. The first case's model checks `channels`, the
// names of channels or columns the table is to show. False on a problem.
bool check_cases(const Registry& reg, const SceneFile& scene, const std::string& scene_arg, std::vector<Case>& cases,
                 const std::vector<std::string>& channels, std::ostream& err,
                 std::vector<std::string>* columns_of_first = nullptr);

// The named cases exist (with suggestions); problems to `errors`.
void check_case_names(const SceneFile& scene, const std::vector<std::string>& names, std::vector<std::string>& errors);

// The dispatcher this process uses (MPI under mpirun, else the local pool).
// Null with worker_done set on an MPI rank other than 0 after it served.
std::unique_ptr<Dispatcher> make_dispatcher(const Registry& reg, const SceneFile& scene, const StudyOptions& opt,
                                            bool& worker_done);

// Runs the unfinished ones of `cases` into out_dir (largest cost first) with
// progress; false when interrupted.
bool run_unfinished(Dispatcher& d, const std::vector<Case>& cases, const std::filesystem::path& out_dir, bool quiet,
                    std::vector<CaseResult>& results);

// A CSV cell (quoted where it holds a comma, quote or newline) and a number written exactly.
std::string csv_cell(const std::string& s);
std::string csv_number(const json& v);

}  // namespace offdyn::study
