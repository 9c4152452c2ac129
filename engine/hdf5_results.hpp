// results.h5 (`offdyn run --format hdf5`): the time series, static results
// and range results of a run in one HDF5 file, for long runs and many
// channels. Written with the HDF5 C library (Debian's libhdf5-dev); a build
// without it still compiles this interface, and open() says so.
//
// Layout (docs/results.md): /time [s]; /channels/COLUMN, one dataset per
// column of timeseries.csv with its unit in the attribute "units";
// /static/COLUMN (scalars, every column of static.json); /ranges/LINE/
// arc_length and /ranges/LINE/KIND/QUANTITY (KIND: static, at, end, min,
// max as in ranges.csv; a repeated kind is KIND_2, KIND_3, ...; attribute
// "time"); root attributes scene, case, status. Rows are buffered and
// written, with the file flushed, at least every 0.5 s of wall time, as the
// CSV is: a killed run keeps what it computed.
#pragma once
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace offdyn {

class RangeRecorder;

class Hdf5Results {
 public:
  static bool available();  // built with HDF5
  // nullptr and a message in `err` if HDF5 is not built in or the file cannot be created.
  // `rows` (the run's expected number of samples) sizes the chunks.
  static std::unique_ptr<Hdf5Results> open(const std::filesystem::path& file, const std::vector<std::string>& columns,
                                           const std::vector<std::string>& units, std::string& err, long rows = 1024);
  virtual ~Hdf5Results() = default;
  // One output sample: `values` in the order of `columns`.
  virtual void row(double t, const double* values) = 0;
  // The static results (each call replaces the last: the last static stage's).
  virtual void set_static(std::vector<std::string> columns, std::vector<std::string> units,
                          std::vector<double> values) = 0;
  // Writes what is buffered, the static and range results and the attributes; closes the file.
  virtual void close(const RangeRecorder* ranges, const std::string& scene, const std::string& case_name,
                     const std::string& status) = 0;
};

}  // namespace offdyn
