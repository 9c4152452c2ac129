#include "engine/hdf5_results.hpp"

#include "engine/ranges.hpp"

#ifdef OFFDYN_HAVE_HDF5
#include <hdf5.h>

#include <algorithm>
#include <chrono>
#include <map>
#endif

namespace offdyn {

#ifndef OFFDYN_HAVE_HDF5

bool Hdf5Results::available() { return false; }

std::unique_ptr<Hdf5Results> Hdf5Results::open(const std::filesystem::path&, const std::vector<std::string>&,
                                               const std::vector<std::string>&, std::string& err, long) {
  err = "this offdyn was built without HDF5: install libhdf5-dev (scripts/install-deps.sh) and rebuild, or use "
        "--format csv";
  return nullptr;
}

#else

namespace {

using Clock = std::chrono::steady_clock;
constexpr hsize_t kBlock = 1024;  // rows buffered before they are written

// Variable-length UTF-8: h5py reads it as a str (a fixed-length one comes back as bytes).
void string_attribute(hid_t obj, const char* name, const std::string& value) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  const hid_t space = H5Screate(H5S_SCALAR);
  if (H5Aexists(obj, name) > 0) H5Adelete(obj, name);
  const hid_t a = H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  const char* text = value.c_str();
  H5Awrite(a, type, &text);
  H5Aclose(a), H5Sclose(space), H5Tclose(type);
}

void number_attribute(hid_t obj, const char* name, double value) {
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(obj, name, H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, H5T_NATIVE_DOUBLE, &value);
  H5Aclose(a), H5Sclose(space);
}

// A 1-D dataset of doubles, written whole.
void write_vector(hid_t parent, const std::string& name, const std::vector<double>& v, const std::string& units) {
  const hsize_t n = v.size();
  const hid_t space = n ? H5Screate_simple(1, &n, nullptr) : H5Screate(H5S_NULL);
  const hid_t d = H5Dcreate2(parent, name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (n) H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  if (!units.empty()) string_attribute(d, "units", units);
  H5Dclose(d), H5Sclose(space);
}

hid_t make_group(hid_t parent, const std::string& name) {
  return H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
}

class Writer : public Hdf5Results {
 public:
  // Chunks of the run's expected rows (16 to 4096): a chunk is allocated
  // whole, so a short run with many columns would otherwise be mostly padding.
  Writer(hid_t file, const std::vector<std::string>& columns, const std::vector<std::string>& units, long rows)
      : file_(file) {
    const hsize_t chunk = hsize_t(std::clamp(rows, 16L, 4096L));
    // Links in creation order, so that h5py lists the columns as timeseries.csv has them.
    const hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
    H5Pset_link_creation_order(gcpl, H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED);
    const hid_t channels = H5Gcreate2(file_, "channels", H5P_DEFAULT, gcpl, H5P_DEFAULT);
    H5Pclose(gcpl);
    const hsize_t zero = 0, unlimited = H5S_UNLIMITED;
    const hid_t space = H5Screate_simple(1, &zero, &unlimited);
    const hid_t props = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(props, 1, &chunk);
    auto make = [&](hid_t parent, const std::string& name, const std::string& unit) {
      const hid_t d = H5Dcreate2(parent, name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, props, H5P_DEFAULT);
      string_attribute(d, "units", unit);
      sets_.push_back(d);
    };
    make(file_, "time", "s");
    for (std::size_t j = 0; j < columns.size(); ++j) make(channels, columns[j], j < units.size() ? units[j] : "");
    H5Pclose(props), H5Sclose(space), H5Gclose(channels);
    buffer_.assign(sets_.size(), std::vector<double>());
    for (auto& b : buffer_) b.reserve(kBlock);
    last_write_ = Clock::now();
  }
  ~Writer() override {
    if (file_ >= 0) close(nullptr, "", "", "");
  }

  void row(double t, const double* values) override {
    buffer_[0].push_back(t);
    for (std::size_t j = 1; j < sets_.size(); ++j) buffer_[j].push_back(values[j - 1]);
    if (buffer_[0].size() >= kBlock || std::chrono::duration<double>(Clock::now() - last_write_).count() > 0.5)
      write_buffer(true);
  }

  void set_static(std::vector<std::string> columns, std::vector<std::string> units,
                  std::vector<double> values) override {
    static_cols_ = std::move(columns), static_units_ = std::move(units), static_values_ = std::move(values);
  }

  void close(const RangeRecorder* ranges, const std::string& scene, const std::string& case_name,
             const std::string& status) override {
    if (file_ < 0) return;
    write_buffer(false);
    for (hid_t d : sets_) H5Dclose(d);
    sets_.clear();
    if (!static_cols_.empty()) {
      const hid_t g = make_group(file_, "static");
      const hid_t space = H5Screate(H5S_SCALAR);
      const hid_t compact = H5Pcreate(H5P_DATASET_CREATE);  // the value in the object's header: no block of its own
      H5Pset_layout(compact, H5D_COMPACT);
      for (std::size_t j = 0; j < static_cols_.size(); ++j) {
        const hid_t d = H5Dcreate2(g, static_cols_[j].c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, compact,
                                   H5P_DEFAULT);
        H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &static_values_[j]);
        if (!static_units_[j].empty()) string_attribute(d, "units", static_units_[j]);
        H5Dclose(d);
      }
      H5Pclose(compact), H5Sclose(space), H5Gclose(g);
    }
    if (ranges && !ranges->empty()) write_ranges(*ranges);
    string_attribute(file_, "scene", scene);
    string_attribute(file_, "case", case_name);
    string_attribute(file_, "status", status);
    H5Fclose(file_);
    file_ = -1;
  }

 private:
  // Appends the buffered rows to every dataset.
  void write_buffer(bool flush) {
    const hsize_t add = buffer_.empty() ? 0 : buffer_[0].size();
    if (add > 0) {
      const hsize_t total = rows_ + add;
      const hid_t mem = H5Screate_simple(1, &add, nullptr);
      for (std::size_t j = 0; j < sets_.size(); ++j) {
        H5Dset_extent(sets_[j], &total);
        const hid_t file_space = H5Dget_space(sets_[j]);
        H5Sselect_hyperslab(file_space, H5S_SELECT_SET, &rows_, nullptr, &add, nullptr);
        H5Dwrite(sets_[j], H5T_NATIVE_DOUBLE, mem, file_space, H5P_DEFAULT, buffer_[j].data());
        H5Sclose(file_space);
        buffer_[j].clear();
      }
      H5Sclose(mem);
      rows_ = total;
    }
    if (flush) H5Fflush(file_, H5F_SCOPE_GLOBAL);
    last_write_ = Clock::now();
  }

  void write_ranges(const RangeRecorder& ranges) {
    static const std::map<std::string, std::string> unit = {
        {"tension", "N"}, {"bending_moment", "N m"}, {"curvature", "1/m"}, {"torque", "N m"}, {"von_mises", "Pa"}};
    auto unit_of = [&](const std::string& q) { return unit.count(q) ? unit.at(q) : std::string(); };
    const hid_t top = make_group(file_, "ranges");
    const auto& lines = ranges.lines();
    for (std::size_t i = 0; i < lines.size(); ++i) {
      const auto& l = lines[i];
      const hid_t g = make_group(top, l.name);
      write_vector(g, "arc_length", l.s, "m");
      std::map<std::string, int> seen;
      for (const auto& snap : ranges.snapshots()) {
        const int k = ++seen[snap.kind];
        const hid_t s = make_group(g, k == 1 ? snap.kind : snap.kind + "_" + std::to_string(k));
        number_attribute(s, "time", snap.t);
        for (std::size_t q = 0; q < l.quantities.size(); ++q)
          write_vector(s, l.quantities[q], snap.values[i][q], unit_of(l.quantities[q]));
        H5Gclose(s);
      }
      for (const auto& [kind, v] : {std::pair{"min", &l.lo}, std::pair{"max", &l.hi}}) {
        const hid_t s = make_group(g, kind);
        for (std::size_t q = 0; q < l.quantities.size(); ++q)
          write_vector(s, l.quantities[q], (*v)[q], unit_of(l.quantities[q]));
        H5Gclose(s);
      }
      H5Gclose(g);
    }
    H5Gclose(top);
  }

  hid_t file_;
  std::vector<hid_t> sets_;  // time, then the columns
  std::vector<std::vector<double>> buffer_;
  hsize_t rows_ = 0;
  Clock::time_point last_write_;
  std::vector<std::string> static_cols_, static_units_;
  std::vector<double> static_values_;
};

}  // namespace

bool Hdf5Results::available() { return true; }

std::unique_ptr<Hdf5Results> Hdf5Results::open(const std::filesystem::path& file,
                                               const std::vector<std::string>& columns,
                                               const std::vector<std::string>& units, std::string& err,
                                               long rows) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are reported here, not printed by the library
  const hid_t f = H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (f < 0) {
    err = "cannot create '" + file.string() + "'";
    return nullptr;
  }
  return std::make_unique<Writer>(f, columns, units, rows);
}

#endif

}  // namespace offdyn
