// The result formats and statistics of a run (issue 18):
// - the ParaView series (--vtk, output.vtk), read back with VTK's own XML
//   reader: every body's shape where the body is (its centre, extents and
//   radius against the pose in timeseries.csv), a marker, the line's nodes
//   with the tension of timeseries.csv at the joints, the rope's tension,
//   the sea's elevation against the Airy formula evaluated here;
// - results.h5 (--format hdf5), read back with the HDF5 C library, against
//   timeseries.csv, static.json and ranges.csv of the same run;
// - summary.json's statistics: a sine (std = A/sqrt 2, up-crossing period
//   T), a sum of sines against Rice's formula from its amplitudes and
//   against counted up-crossings, and a shipped irregular-sea run against
//   timeseries.csv (std, times of the extremes, DAF over static.json).
// In a build without VTK or HDF5 the same commands must exit 2 saying so.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include <nlohmann/json.hpp>

#include "engine/column_stats.hpp"
#include "engine/hdf5_results.hpp"
#include "engine/vtk_series.hpp"
#include "tests/test_util.hpp"

#ifdef OFFDYN_HAVE_VTK
#include <vtkCellData.h>
#include <vtkCompositeDataSet.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkInformation.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkStructuredGrid.h>
#include <vtkXMLMultiBlockDataReader.h>
#endif
#ifdef OFFDYN_HAVE_HDF5
#include <hdf5.h>
#endif

namespace {

using nlohmann::json;
using offdyn::test::read_text;
using offdyn::test::run_offdyn_cli;

std::string tmp(const std::string& name) {
  return testing::TempDir() + "/" + name + "_" + std::to_string(::getpid());
}
std::string src(const std::string& rel) { return std::string(OFFDYN_SOURCE_DIR) + "/" + rel; }

using offdyn::test::read_csv;
using Csv = offdyn::test::CsvTable;

std::string write_scene(const std::string& name, const std::string& text) {
  const std::string path = tmp(name) + ".json";
  std::ofstream(path) << text;
  return path;
}

// Five bodies of every kind of drawing, a line, a rope, a regular wave.
// Free fall for 0.2 s; no body rotates (no moments act on them).
const char* kDrawnScene = R"JSON({
  "environment": { "water": { "depth": 50 },
                   "waves": { "type": "airy", "height": 2, "period": 6, "direction_deg": 0 } },
  "bodies": [
    { "name": "crate", "type": "rigid", "mass": 1000, "shape": { "box": [2, 1, 0.5] }, "position": [0, 0, 10] },
    { "name": "drum", "type": "rigid", "mass": 500, "shape": { "cylinder": { "diameter": 1, "length": 3 } },
      "position": [5, 0, 10], "orientation": { "euler_zyx_deg": [0, 90, 0] } },
    { "name": "ball", "type": "rigid", "mass": 100, "shape": { "sphere": { "diameter": 0.8 } }, "position": [-5, 0, 10] },
    { "name": "hook", "type": "point_mass", "mass": 10, "position": [0, 5, 10] },
    { "name": "barge", "type": "kinematic", "shape": { "box": [20, 8, 3] } }
  ],
  "assemblies": [
    { "name": "riser", "type": "line", "elements": 10, "from": [0, 0, -50], "to": [30, 0, 0], "length": 70,
      "section": { "mass_per_length": 100, "diameter": 0.2, "EA": 1e8, "EI": 1e5, "GJ": 1e5 },
      "ends": { "first": { "joint": "spherical", "body": "ground" },
                "last": { "joint": "spherical", "body": "barge" } } } ],
  "forces": [ { "name": "sling", "type": "rope", "path": [[0, 5, 20], "hook"], "EA": 1e6, "length": 9.9 } ],
  "analysis": [ { "type": "dynamic", "t_end": 0.2, "solver": { "type": "dopri5", "rtol": 1e-8 } } ],
  "output": { "dt": 0.05 }
})JSON";

// Wavenumber of the 6 s wave in 50 m of water: omega^2 = g k tanh(k d) by Newton's method.
[[maybe_unused]] double wavenumber(double omega, double d, double g) {
  double k = omega * omega / g;
  for (int i = 0; i < 50; ++i) {
    const double f = g * k * std::tanh(k * d) - omega * omega;
    const double df = g * std::tanh(k * d) + g * k * d / std::pow(std::cosh(k * d), 2);
    k -= f / df;
  }
  return k;
}

// The frames that animation.pvd lists: (time, file).
std::vector<std::pair<double, std::string>> pvd_frames(const std::string& dir) {
  const std::string text = read_text(dir + "/animation.pvd");
  std::vector<std::pair<double, std::string>> out;
  const std::regex ds("<DataSet timestep=\"([^\"]+)\"[^>]*file=\"([^\"]+)\"");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), ds); it != std::sregex_iterator(); ++it)
    out.push_back({std::stod((*it)[1]), (*it)[2]});
  return out;
}

}  // namespace

#ifdef OFFDYN_HAVE_VTK
namespace {

struct Frame {
  vtkSmartPointer<vtkMultiBlockDataSet> mb;
  vtkDataObject* block(const std::string& name) const {
    for (unsigned i = 0; i < mb->GetNumberOfBlocks(); ++i)
      if (mb->HasMetaData(i) && name == mb->GetMetaData(i)->Get(vtkCompositeDataSet::NAME())) return mb->GetBlock(i);
    return nullptr;
  }
};
Frame read_frame(const std::string& file) {
  vtkNew<vtkXMLMultiBlockDataReader> r;
  r->SetFileName(file.c_str());
  r->Update();
  Frame f;
  f.mb = vtkMultiBlockDataSet::SafeDownCast(r->GetOutput());
  EXPECT_TRUE(f.mb) << file;
  return f;
}

// Points of the cells of body `id` in the bodies block.
std::vector<offdyn::Vec3> body_points(vtkPolyData* pd, int id) {
  std::vector<offdyn::Vec3> out;
  std::vector<char> seen(pd->GetNumberOfPoints(), 0);
  vtkDataArray* ids = pd->GetCellData()->GetArray("body_id");
  for (vtkIdType c = 0; c < pd->GetNumberOfCells(); ++c) {
    if (int(ids->GetTuple1(c)) != id) continue;
    vtkIdType n;
    const vtkIdType* pts;
    pd->GetCellPoints(c, n, pts);
    for (vtkIdType k = 0; k < n; ++k)
      if (!seen[pts[k]]) {
        seen[pts[k]] = 1;
        double p[3];
        pd->GetPoint(pts[k], p);
        out.emplace_back(p[0], p[1], p[2]);
      }
  }
  return out;
}

offdyn::Vec3 csv_vec(const Csv& csv, const std::string& ch, std::size_t row) {
  return {csv.col.at(ch + ".x")[row], csv.col.at(ch + ".y")[row], csv.col.at(ch + ".z")[row]};
}

}  // namespace

TEST(VtkSeries, ReadsBackWithVtkShapesLinesRopesAndSea) {
  const std::string scene = write_scene("vtk_scene", kDrawnScene), out = tmp("vtk_run");
  const auto r = run_offdyn_cli("run " + scene + " --quiet --vtk --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  const Csv csv = read_csv(out + "/timeseries.csv");
  const auto frames = pvd_frames(out);
  ASSERT_EQ(frames.size(), 5u);  // every output.dt: 0, 0.05, ..., 0.2
  EXPECT_EQ(json::parse(read_text(out + "/summary.json"))["vtk_frames"], 5);
  const double k = wavenumber(2 * M_PI / 6, 50, 9.81), omega = 2 * M_PI / 6;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const double t = frames[i].first;
    EXPECT_NEAR(t, csv.col.at("time")[i], 1e-12);
    const Frame f = read_frame(out + "/" + frames[i].second);
    ASSERT_TRUE(f.mb);
    // Bodies: ground and the line's elements are not drawn.
    auto* bodies = vtkPolyData::SafeDownCast(f.block("bodies"));
    ASSERT_TRUE(bodies);
    auto* names = vtkStringArray::SafeDownCast(bodies->GetFieldData()->GetAbstractArray("names"));
    ASSERT_TRUE(names);
    ASSERT_EQ(names->GetNumberOfValues(), 5);
    std::map<std::string, int> id;
    for (int b = 0; b < 5; ++b) id[names->GetValue(b)] = b;
    // CSV positions carry 12 digits: 1e-9 m at 10 m.
    const double tol = 1e-9;
    {  // the crate: a box of 2 x 1 x 0.5 m centred on its centre of mass, axes unturned
      const auto p = body_points(bodies, id.at("crate"));
      offdyn::Vec3 lo = p[0], hi = p[0];
      for (const auto& x : p) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
      const offdyn::Vec3 c = csv_vec(csv, "crate.position", i);
      EXPECT_NEAR((0.5 * (lo + hi) - c).norm(), 0, tol) << t;
      EXPECT_NEAR((hi - lo - offdyn::Vec3(2, 1, 0.5)).norm(), 0, 1e-12) << t;
    }
    {  // the drum pitched 90 deg: its axis is world x; radius 0.5, length 3
      const auto p = body_points(bodies, id.at("drum"));
      const offdyn::Vec3 c = csv_vec(csv, "drum.position", i);
      double rmax = 0, xmax = 0;
      for (const auto& x : p) {
        const offdyn::Vec3 d = x - c;
        rmax = std::max(rmax, std::hypot(d.y(), d.z())), xmax = std::max(xmax, std::abs(d.x()));
      }
      EXPECT_NEAR(rmax, 0.5, tol);
      EXPECT_NEAR(xmax, 1.5, tol);
    }
    {  // the ball: every point 0.4 m from its centre
      const offdyn::Vec3 c = csv_vec(csv, "ball.position", i);
      for (const auto& x : body_points(bodies, id.at("ball"))) ASSERT_NEAR((x - c).norm(), 0.4, tol);
    }
    {  // the hook has no shape: one vertex where it is
      const auto p = body_points(bodies, id.at("hook"));
      ASSERT_EQ(p.size(), 1u);
      EXPECT_NEAR((p[0] - csv_vec(csv, "hook.position", i)).norm(), 0, tol);
    }
    EXPECT_EQ(body_points(bodies, id.at("barge")).size(), 24u);  // vtkCubeSource: 4 points per face
    // The crate's points move with its velocity (no rotation).
    vtkDataArray* vel = bodies->GetPointData()->GetArray("velocity");
    ASSERT_TRUE(vel);
    // The line: 11 nodes, the tension of timeseries.csv at the 9 joints.
    auto* lines = vtkPolyData::SafeDownCast(f.block("lines"));
    ASSERT_TRUE(lines);
    ASSERT_EQ(lines->GetNumberOfPoints(), 11);
    EXPECT_EQ(lines->GetNumberOfCells(), 10);
    vtkDataArray* T = lines->GetPointData()->GetArray("tension");
    vtkDataArray* s = lines->GetPointData()->GetArray("arc_length");
    ASSERT_TRUE(T && s && lines->GetPointData()->GetArray("bending_moment") &&
                lines->GetPointData()->GetArray("von_mises") && lines->GetPointData()->GetArray("curvature"));
    for (int j = 0; j < 9; ++j) {
      const double ref = csv.col.at("riser.tension." + std::to_string(j))[i];
      EXPECT_NEAR(T->GetTuple1(j + 1), ref, 1e-10 * std::abs(ref) + 1e-6) << j;
      EXPECT_NEAR(s->GetTuple1(j + 1), 7.0 * (j + 1), 1e-12);
    }
    EXPECT_EQ(T->GetTuple1(0), T->GetTuple1(1));    // the ends carry the nearest joint's
    EXPECT_EQ(T->GetTuple1(10), T->GetTuple1(9));
    // The first node is the first element's end, half an element (7 m / 2)
    // from its centre, and near the anchor that holds it: the joint sits
    // where the catenary starts, which the straight element of 7 m of arc
    // overshoots by half the chord's shortfall (a few cm here).
    double p0[3];
    lines->GetPoint(0, p0);
    const offdyn::Vec3 first(p0[0], p0[1], p0[2]);
    EXPECT_NEAR((first - csv_vec(csv, "riser.0.position", i)).norm(), 3.5, tol);
    EXPECT_LT((first - offdyn::Vec3(0, 0, -50)).norm(), 0.1);
    // The rope: one segment with the rope's tension.
    auto* ropes = vtkPolyData::SafeDownCast(f.block("ropes"));
    ASSERT_TRUE(ropes);
    ASSERT_EQ(ropes->GetNumberOfCells(), 1);
    const double ts = csv.col.at("sling.tension")[i];
    EXPECT_NEAR(ropes->GetCellData()->GetArray("tension")->GetTuple1(0), ts, 1e-10 * std::abs(ts) + 1e-9);
    // The sea: 41 x 41 points at the Airy elevation (H/2) cos(omega t - k x).
    auto* sea = vtkStructuredGrid::SafeDownCast(f.block("sea"));
    ASSERT_TRUE(sea);
    int dims[3];
    sea->GetDimensions(dims);
    EXPECT_EQ(dims[0], 41);
    EXPECT_EQ(dims[1], 41);
    vtkDataArray* eta = sea->GetPointData()->GetArray("elevation");
    ASSERT_TRUE(eta);
    for (vtkIdType q = 0; q < sea->GetNumberOfPoints(); q += 37) {
      double x[3];
      sea->GetPoint(q, x);
      const double ref = 1.0 * std::cos(omega * t - k * x[0]);
      EXPECT_NEAR(eta->GetTuple1(q), ref, 1e-9);
      EXPECT_NEAR(x[2], ref, 1e-9);
    }
  }
}

TEST(VtkSeries, SceneBlockSetsTheFrameIntervalAndTheSeaGrid) {
  std::string text = kDrawnScene;
  text.replace(text.find("\"output\": { \"dt\": 0.05 }"), 24,
               "\"output\": { \"dt\": 0.05, \"vtk\": { \"dt\": 0.1, \"sea_x\": [-10, 10], \"sea_y\": [0, 4], "
               "\"sea_points\": [5, 3] } }");
  const std::string scene = write_scene("vtk_block", text), out = tmp("vtk_block_run");
  const auto r = run_offdyn_cli("run " + scene + " --quiet --out " + out);  // no --vtk: the block asks for it
  ASSERT_EQ(r.code, 0) << r.err;
  const auto frames = pvd_frames(out);
  ASSERT_EQ(frames.size(), 3u);  // 0, 0.1, 0.2
  EXPECT_NEAR(frames[1].first, 0.1, 1e-12);
  const Frame f = read_frame(out + "/" + frames[2].second);
  auto* sea = vtkStructuredGrid::SafeDownCast(f.block("sea"));
  ASSERT_TRUE(sea);
  EXPECT_EQ(sea->GetNumberOfPoints(), 15);
  double b[6];
  sea->GetBounds(b);
  EXPECT_DOUBLE_EQ(b[0], -10);
  EXPECT_DOUBLE_EQ(b[1], 10);
  EXPECT_DOUBLE_EQ(b[2], 0);
  EXPECT_DOUBLE_EQ(b[3], 4);
  // A bad grid is the scene's error, at its pointer.
  text.replace(text.find("[5, 3]"), 6, "[1, 3]");
  const auto bad = run_offdyn_cli("run " + write_scene("vtk_bad", text) + " --quiet --out " + out);
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("/output/vtk/sea_points"), std::string::npos) << bad.err;
}
#else
TEST(VtkSeries, SaysItIsUnavailable) {
  const std::string scene = write_scene("vtk_scene", kDrawnScene);
  const auto r = run_offdyn_cli("run " + scene + " --quiet --vtk --out " + tmp("vtk_none"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("built without VTK"), std::string::npos) << r.err;
  EXPECT_FALSE(offdyn::VtkSeries::available());
  EXPECT_FALSE(std::filesystem::exists(tmp("vtk_none") + "/timeseries.csv"));  // said before anything is written
}
#endif

#ifdef OFFDYN_HAVE_HDF5
namespace {

std::vector<double> h5_vector(hid_t file, const std::string& path) {
  const hid_t d = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  EXPECT_GE(d, 0) << path;
  if (d < 0) return {};
  const hid_t sp = H5Dget_space(d);
  const hssize_t n = H5Sget_simple_extent_npoints(sp);
  std::vector<double> v(n);
  if (n > 0) H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(sp), H5Dclose(d);
  return v;
}
std::string h5_string_attribute(hid_t file, const std::string& obj, const char* name) {
  const hid_t a = H5Aopen_by_name(file, obj.c_str(), name, H5P_DEFAULT, H5P_DEFAULT);
  if (a < 0) return "<none>";
  const hid_t type = H5Aget_type(a);
  std::string s = "<not a variable-length string>";
  if (H5Tis_variable_str(type) > 0) {
    char* text = nullptr;
    H5Aread(a, type, &text);
    s = text ? text : "";
    H5free_memory(text);
  }
  H5Tclose(type), H5Aclose(a);
  return s;
}
void expect_close(const std::vector<double>& h5, const std::vector<double>& csv, double rel, const std::string& what) {
  ASSERT_EQ(h5.size(), csv.size()) << what;
  for (std::size_t i = 0; i < h5.size(); ++i)
    ASSERT_NEAR(h5[i], csv[i], rel * std::abs(csv[i]) + 1e-300) << what << " [" << i << "]";
}

}  // namespace

TEST(Hdf5Results, HoldsTheCsvColumnsWithUnitsStaticsAndRanges) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  // The J-lay pipe in W1: a static stage, 0.5 s of motion, a line.
  const std::string out = tmp("h5_jlay");
  const auto r = run_offdyn_cli("run " + src("models/jlay/jlay.json") +
                                " --case W1 --quiet --t-end 0.5 --format csv,hdf5 --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  const Csv csv = read_csv(out + "/timeseries.csv");
  const json summary = json::parse(read_text(out + "/summary.json"));
  const hid_t f = H5Fopen((out + "/results.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  // timeseries.csv prints 12 digits: the doubles agree to 1e-11.
  expect_close(h5_vector(f, "/time"), csv.col.at("time"), 1e-11, "time");
  EXPECT_EQ(h5_string_attribute(f, "/time", "units"), "s");
  for (const auto& c : csv.header) {
    if (c == "time") continue;
    expect_close(h5_vector(f, "/channels/" + c), csv.col.at(c), 1e-11, c);
    const json& u = summary["units"];
    const std::string unit = u.contains(c) ? u[c] : u[c.substr(0, c.rfind('.'))];
    EXPECT_EQ(h5_string_attribute(f, "/channels/" + c, "units"), unit) << c;
  }
  EXPECT_EQ(h5_string_attribute(f, "/", "status"), "ok");
  EXPECT_EQ(h5_string_attribute(f, "/", "case"), "W1");
  // static.json: every column (JSON keeps the double exactly).
  const json st = json::parse(read_text(out + "/static.json"));
  for (const auto& [c, v] : st.items()) {
    const auto h = h5_vector(f, "/static/" + c);
    ASSERT_EQ(h.size(), 1u) << c;
    ASSERT_EQ(h[0], v.get<double>()) << c;
  }
  // ranges.csv (10 digits) per kind and quantity.
  const Csv ranges = read_csv(out + "/ranges.csv");
  std::map<std::string, std::map<std::string, std::vector<double>>> kind;  // kind -> quantity -> values
  for (std::size_t i = 0; i < ranges.cells.size(); ++i)
    for (std::size_t q = 3; q < ranges.header.size(); ++q)
      kind[ranges.cells[i][1]][ranges.header[q]].push_back(ranges.col.at(ranges.header[q])[i]);
  ASSERT_EQ(kind.size(), 4u);  // static, end, min, max
  for (const auto& [k, qs] : kind)
    for (const auto& [q, v] : qs) {
      const std::string path = q == "arc_length" ? "/ranges/pipe/arc_length" : "/ranges/pipe/" + k + "/" + q;
      expect_close(h5_vector(f, path), v, 1e-9, path);
    }
  H5Fclose(f);
  // Range graphs of a run that has results.h5 alone show what ranges.csv holds.
  const std::string alone = out + "/h5_only";
  std::filesystem::create_directories(alone);
  for (const char* file : {"results.h5", "summary.json"})
    std::filesystem::copy_file(out + "/" + file, alone + "/" + file);
  const auto plot = run_offdyn_cli("plot " + alone + " --ranges");
  ASSERT_EQ(plot.code, 0) << plot.err;
  const json figures = json::parse(read_text(alone + "/plots/plots.json"))["figures"];
  ASSERT_EQ(figures.size(), 3u);  // tension, bending moment, von Mises
  for (const auto& fig : figures) {
    const std::string q = fig["channel"].get<std::string>().substr(5);  // "pipe."
    ASSERT_EQ(fig["series"].size(), 4u);  // min, max, static, end
    for (const auto& ser : fig["series"]) {
      const std::string label = ser["label"];
      const auto& v = kind.at(label.substr(0, label.find(' ')))[q];
      EXPECT_NEAR(ser["max"].get<double>(), *std::max_element(v.begin(), v.end()), 1e-9 * std::abs(ser["max"].get<double>()))
          << q << ' ' << label;
    }
  }
}

TEST(Hdf5Results, AloneReplacesTheCsvAndReadsWithH5py) {
  const std::string out = tmp("h5_snap");
  const auto r = run_offdyn_cli("run " + src("models/examples/snap_load.json") +
                                " --quiet --t-end 0.6 --format hdf5 --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out + "/timeseries.csv"));
  const json summary = json::parse(read_text(out + "/summary.json"));
  EXPECT_EQ(summary["files"], json::array({"results.h5"}));
  const hid_t f = H5Fopen((out + "/results.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const auto T = h5_vector(f, "/channels/hoist.tension");
  EXPECT_EQ(long(T.size()), summary["rows"].get<long>());
  EXPECT_EQ(*std::max_element(T.begin(), T.end()), summary["channels"]["hoist.tension"]["max"].get<double>());
  H5Fclose(f);
  // `offdyn plot` reads the time series from results.h5 when there is no CSV.
  const auto plot = run_offdyn_cli("plot " + out);
  ASSERT_EQ(plot.code, 0) << plot.err;
  const json figures = json::parse(read_text(out + "/plots/plots.json"))["figures"];
  ASSERT_EQ(figures.size(), 3u);
  EXPECT_EQ(figures[0]["series"][0]["points"], summary["rows"]);
  EXPECT_EQ(figures[0]["series"][0]["max"].get<double>(), summary["channels"]["hoist.tension"]["max"].get<double>());
  // The example of docs/results.md, as written there but for the folder, where h5py is installed.
  if (std::system("/usr/bin/python3 -c 'import h5py' 2>/dev/null") != 0) GTEST_SKIP() << "no python3-h5py";
  const std::string doc = read_text(src("docs/results.md"));
  const auto from = doc.find("```python\n"), to = doc.find("```", from + 10);
  ASSERT_NE(from, std::string::npos);
  std::string example = doc.substr(from + 10, to - from - 10);
  EXPECT_EQ(std::count(example.begin(), example.end(), '\n'), 5);  // five lines
  example.replace(example.find("results/snap_load"), 17, out);
  const std::string py = tmp("h5py_example") + ".py", log = tmp("h5py_log");
  std::ofstream(py) << example;
  ASSERT_EQ(std::system(("/usr/bin/python3 " + py + " > " + log).c_str()), 0) << read_text(log);
  std::istringstream in(read_text(log));
  double tmax, t_at;
  std::string unit;
  in >> unit >> tmax >> t_at;
  EXPECT_EQ(unit, "N");
  EXPECT_EQ(tmax, summary["channels"]["hoist.tension"]["max"].get<double>());  // numpy's repr round-trips
  EXPECT_NEAR(t_at, summary["channels"]["hoist.tension"]["t_max"].get<double>(), 1e-12);
  std::string rest;
  std::getline(in, rest), std::getline(in, rest);
  EXPECT_EQ(rest, "['hoist.tension', 'load.position.z', 'deck.normal_force']");  // the scene's order, not sorted
  EXPECT_EQ(unit, "N");
}
#else
TEST(Hdf5Results, SaysItIsUnavailable) {
  const auto r = run_offdyn_cli("run " + src("models/examples/snap_load.json") + " --quiet --t-end 0.01 --format hdf5 --out " +
                                tmp("h5_none"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("built without HDF5"), std::string::npos) << r.err;
}
#endif

// A sine of amplitude A and period T sampled 100 times per period, 20001
// samples over 200 periods. The std over the samples is A / sqrt(2) times
// sqrt(20000/20001) (the last sample repeats the first phase); Rice's
// up-crossing period uses the difference quotients, whose mean square over
// whole periods is (A omega)^2 / 2 sinc^2(omega dt / 2): Tz = T
// sqrt(20000/20001) / sinc(omega dt / 2), within (omega dt)^2 / 24 = 1.6e-4
// of T. Both closed forms hold to round-off (1e-10 relative allows for
// 20000 summed terms).
TEST(SummaryStatistics, SineHasStdAOverRoot2AndUpcrossingPeriodT) {
  const double A = 3, T = 2, c = 10, dt = T / 100, w = 2 * M_PI / T;
  offdyn::ColumnStats s;
  for (int i = 0; i <= 20000; ++i) s.add(i * dt, c + A * std::sin(w * i * dt));
  const double window = std::sqrt(20000.0 / 20001.0), x = w * dt / 2;
  EXPECT_NEAR(s.mean(), c, 1e-12);
  EXPECT_NEAR(s.std_dev(), A / std::sqrt(2.0) * window, 1e-10 * A);
  EXPECT_NEAR(s.upcrossing_period(), T * window / (std::sin(x) / x), 1e-10 * T);
  EXPECT_NEAR(s.upcrossing_period(), T, T * (w * dt) * (w * dt) / 24);
  const json j = s.to_json(c, false);
  EXPECT_NEAR(std::fmod(j["t_max"].get<double>(), T), 0.25 * T, 1e-9);  // at a crest (round-off picks which)
  EXPECT_NEAR(std::fmod(j["t_min"].get<double>(), T), 0.75 * T, 1e-9);
  EXPECT_NEAR(j["max"].get<double>(), c + A, 1e-12);
  EXPECT_NEAR(j["daf"].get<double>(), (c + A) / c, 1e-12);
  EXPECT_FALSE(j.contains("upcrossing_period"));  // only for irregular seas
  const json negative = offdyn::ColumnStats(s).to_json(-c, false);
  EXPECT_NEAR(negative["daf"].get<double>(), (c - A) / -c, 1e-12);  // the extreme on the static value's side
}

// A sum of 30 sines of random phases (a Gaussian-like irregular record):
// std and Tz against m0 = sum a^2/2 and m2 = sum a^2 w^2/2, and Tz against
// the up-crossings of the mean counted in the record; MPM from them.
TEST(SummaryStatistics, IrregularRecordAgreesWithRiceAndWithCountedUpcrossings) {
  std::vector<double> a, w, ph;
  unsigned seed = 7;
  auto rnd = [&] { return (seed = seed * 1103515245u + 12345u) / 4294967296.0; };
  double m0 = 0, m2 = 0;
  for (int i = 0; i < 30; ++i) {
    w.push_back(0.6 + 0.04 * (i + rnd())), a.push_back(0.3 * std::exp(-0.5 * std::pow((w.back() - 1.0) / 0.25, 2)));
    ph.push_back(2 * M_PI * rnd());
    m0 += a.back() * a.back() / 2, m2 += a.back() * a.back() * w.back() * w.back() / 2;
  }
  const double dt = 0.05, duration = 10800;  // three hours
  offdyn::ColumnStats s;
  std::vector<double> x;
  for (int i = 0; i * dt <= duration; ++i) {
    double v = 0;
    for (std::size_t k = 0; k < a.size(); ++k) v += a[k] * std::cos(w[k] * i * dt + ph[k]);
    s.add(i * dt, v), x.push_back(v);
  }
  // Cross terms of distinct frequencies average out over the record: about
  // 1 / (dw T) = 0.2 % here; allow 1 %.
  EXPECT_NEAR(s.std_dev(), std::sqrt(m0), 0.01 * std::sqrt(m0));
  const double tz = 2 * M_PI * std::sqrt(m0 / m2);
  EXPECT_NEAR(s.upcrossing_period(), tz, 0.01 * tz);
  long up = 0;
  for (std::size_t i = 1; i < x.size(); ++i) up += x[i - 1] < s.mean() && x[i] >= s.mean();
  const double counted = duration / double(up);  // ~1700 crossings: sampling error about 2.5 %
  EXPECT_NEAR(s.upcrossing_period(), counted, 0.05 * counted);
  const json j = s.to_json(NAN, true);
  const double N = duration / s.upcrossing_period();
  EXPECT_NEAR(j["mpm_max"].get<double>(), s.mean() + s.std_dev() * std::sqrt(2 * std::log(N)), 1e-12);
  EXPECT_NEAR(j["mpm_min"].get<double>(), s.mean() - s.std_dev() * std::sqrt(2 * std::log(N)), 1e-12);
  // The largest of ~1700 Rayleigh maxima lies near the MPM (within its spread, ~0.3 sigma ... 1 sigma here).
  EXPECT_NEAR(s.max, j["mpm_max"].get<double>(), 1.0 * s.std_dev());
}

// The shipped splash-zone lift in its JONSWAP sea, 20 s: summary.json's
// statistics against timeseries.csv and static.json, computed here.
TEST(SummaryStatistics, IrregularSeaRunHasDafStdExtremeTimesAndMpm) {
  const std::string out = tmp("stats_splash");
  const auto r = run_offdyn_cli("run " + src("models/examples/splash_zone.json") + " --quiet --t-end 20 --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  const Csv csv = read_csv(out + "/timeseries.csv");
  const json summary = json::parse(read_text(out + "/summary.json"));
  const json st = json::parse(read_text(out + "/static.json"));
  const auto& t = csv.col.at("time");
  for (const auto& c : csv.header) {
    if (c == "time") continue;
    const auto& v = csv.col.at(c);
    const json& s = summary["channels"][c];
    double mean = 0, var = 0;
    for (double x : v) mean += x / v.size();
    for (double x : v) var += (x - mean) * (x - mean) / v.size();
    const double scale = std::max(std::abs(mean), std::sqrt(var)) + 1e-300;
    EXPECT_NEAR(s["std"].get<double>(), std::sqrt(var), 1e-9 * scale) << c;
    const auto hi = std::max_element(v.begin(), v.end()), lo = std::min_element(v.begin(), v.end());
    // The sample at each extreme's time holds the extreme (the CSV's 12
    // digits may tie samples that differ beyond them, so not the index).
    for (const auto& [key, ext] : {std::pair{"t_max", *hi}, std::pair{"t_min", *lo}}) {
      const auto at = std::find_if(t.begin(), t.end(), [&](double x) { return std::abs(x - s[key].get<double>()) < 1e-9; });
      ASSERT_NE(at, t.end()) << c << ' ' << key;
      EXPECT_NEAR(v[at - t.begin()], ext, 1e-11 * scale) << c << ' ' << key;
    }
    EXPECT_TRUE(s.contains("upcrossing_period") && s.contains("mpm_max")) << c;
    const double sv = st.at(c).get<double>();
    EXPECT_EQ(s["static"].get<double>(), sv) << c;
    if (sv != 0) {
      EXPECT_NEAR(s["daf"].get<double>(), (sv > 0 ? *hi : *lo) / sv, 1e-11 * std::abs(s["daf"].get<double>())) << c;
    }
  }
  EXPECT_GT(summary["channels"]["hoist.tension"]["daf"].get<double>(), 1.0);
  // No waves, no static stage: neither Tz nor a DAF.
  const std::string snap = tmp("stats_snap");
  ASSERT_EQ(run_offdyn_cli("run " + src("models/examples/snap_load.json") + " --quiet --t-end 0.1 --out " + snap).code, 0);
  const json s2 = json::parse(read_text(snap + "/summary.json"))["channels"]["hoist.tension"];
  EXPECT_FALSE(s2.contains("daf") || s2.contains("upcrossing_period") || s2.contains("mpm_max")) << s2;
  EXPECT_TRUE(s2.contains("std") && s2.contains("t_max"));
}

// A failed run (a rope hauled in to its floor at t = 1 s, exit 3) keeps
// every format up to the failure, and its partial results still plot.
TEST(FailedRun, KeepsItsResultsInEveryFormatAndStillPlots) {
  const std::string scene = write_scene("failed_haul", R"JSON({
    "motions": { "haul": { "type": "expr", "value": "-0.5*t", "rate": "-0.5" } },
    "bodies": [ { "name": "load", "type": "point_mass", "mass": 100, "position": [0, 0, -1],
                  "shape": { "sphere": { "diameter": 0.3 } } } ],
    "forces": [ { "name": "hoist", "type": "rope", "path": [[0, 0, 0], "load"], "EA": 1e5, "length": 1,
                  "payout": "haul", "min_length": 0.5 } ],
    "analysis": [ { "type": "dynamic", "t_end": 2, "solver": { "type": "rk4", "dt": 1e-4 } } ],
    "output": { "dt": 0.05 } })JSON");
  const std::string out = tmp("failed_run");
  std::string args = " --quiet --out " + out;
  if (offdyn::VtkSeries::available()) args += " --vtk";
  if (offdyn::Hdf5Results::available()) args += " --format csv,hdf5";
  const auto r = run_offdyn_cli("run " + scene + args);
  ASSERT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("hauled in to its floor"), std::string::npos) << r.err;
  const Csv csv = read_csv(out + "/timeseries.csv");
  const std::size_t rows = csv.col.at("time").size();
  EXPECT_NEAR(csv.col.at("time").back(), 1.0, 0.05 + 1e-9);  // the samples up to the stop at 1 s
  const json summary = json::parse(read_text(out + "/summary.json"));
  EXPECT_EQ(summary["status"], "failed");
  if (offdyn::VtkSeries::available()) {
    const auto frames = pvd_frames(out);
    EXPECT_EQ(frames.size(), rows);  // a frame per output sample, all listed
    EXPECT_TRUE(std::filesystem::exists(out + "/" + frames.back().second));
  }
#ifdef OFFDYN_HAVE_HDF5
  const hid_t f = H5Fopen((out + "/results.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(h5_vector(f, "/time").size(), rows);
  EXPECT_EQ(h5_string_attribute(f, "/", "status"), "failed");
  H5Fclose(f);
#endif
  const auto plot = run_offdyn_cli("plot " + out + " --channels hoist.tension");
  ASSERT_EQ(plot.code, 0) << plot.err;
  const json plots = json::parse(read_text(out + "/plots/plots.json"));
  EXPECT_EQ(plots["rows"], rows);
}

// A drawing-only shape is checked as a rigid body's is: exactly one solid,
// positive sizes, unknown keys refused (exit 2 at the JSON pointer).
TEST(BodyShape, DrawingOnlyShapesAreChecked) {
  const std::string scene = write_scene("shape_bad", R"JSON({
    "bodies": [
      { "name": "hook", "type": "point_mass", "mass": 1, "shape": { "box": [1, 1, 1], "sphere": { "diameter": 1 } } },
      { "name": "deck", "type": "kinematic", "shape": { "cylinder": { "diameter": -1, "length": 2 } } },
      { "name": "pad", "type": "kinematic", "shape": { "cone": { "diameter": 1 } } } ],
    "analysis": [ { "type": "dynamic", "t_end": 0.1 } ] })JSON");
  const auto r = run_offdyn_cli("validate " + scene);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("/bodies/0/shape: give exactly one of box, cylinder, sphere"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("/bodies/1/shape/cylinder/diameter"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("/bodies/2/shape/cone"), std::string::npos) << r.err;
}
