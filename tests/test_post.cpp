// `offdyn plot` and `offdyn report` end to end on shipped scenes: the PNG
// files are PNG images of the figure size with drawn (coloured) curves, one
// figure per channel; what each figure shows (plots.json, read back from the
// figure's own lines) equals timeseries.csv and ranges.csv, parsed here
// independently; the report holds the summary numbers, the times of the
// extremes (found here from the CSV) and the images; bad input exits 2.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "tests/test_util.hpp"

namespace {

using nlohmann::json;

struct Result {
  int code;
  std::string output;
};

// `env` goes before the program on the shell line ("OFFDYN_PYTHON=... ").
Result run_cmd(const std::string& program, const std::string& args, const std::string& env = "") {
  static int calls = 0;
  const std::string log = testing::TempDir() + "/offdyn_post_" + std::to_string(getpid()) + "_" +
                          std::to_string(++calls) + ".log";
  const int status = std::system((env + program + " " + args + " > " + log + " 2>&1").c_str());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WEXITSTATUS(status), ss.str()};
}
Result run_offdyn(const std::string& args, const std::string& env = "") { return run_cmd(OFFDYN_BIN, args, env); }

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string src(const std::string& rel) { return std::string(OFFDYN_SOURCE_DIR) + "/" + rel; }

// ctest runs the tests in parallel processes: a folder of each process's own.
std::string tmp(const std::string& name) { return testing::TempDir() + "/" + name + "_" + std::to_string(getpid()); }

using offdyn::test::read_csv;
using Csv = offdyn::test::CsvTable;

// Width and height from the IHDR chunk of a PNG file (0, 0 if not a PNG).
std::pair<int, int> png_size(const std::string& path) {
  const std::string b = read(path);
  if (b.size() < 24 || b.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0 || b.compare(12, 4, "IHDR") != 0) return {0, 0};
  auto be32 = [&](std::size_t i) {
    return int((unsigned char)b[i]) << 24 | int((unsigned char)b[i + 1]) << 16 | int((unsigned char)b[i + 2]) << 8 |
           int((unsigned char)b[i + 3]);
  };
  return {be32(16), be32(20)};
}

// Pixels of a clearly coloured (not grey) hue in each PNG: the plotted
// curves; the frame, grid and text are black or grey. Decoded by
// matplotlib's reader (one interpreter for all files), not by the code tested.
std::vector<long> coloured_pixels(const std::vector<std::string>& pngs) {
  std::string files;
  for (const auto& p : pngs) files += " " + p;
  const Result r = run_cmd(OFFDYN_PYTHON_EXE, "-c \"import sys, matplotlib.image as m\n"
                           "for f in sys.argv[1:]: a = m.imread(f)[..., :3]; print(int(((a.max(-1) - a.min(-1)) > 0.3).sum()))\"" +
                           files);
  std::vector<long> out;
  std::stringstream in(r.output);
  for (long n; in >> n;) out.push_back(n);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(out.size(), pngs.size()) << r.output;
  return out;
}

std::string g6(double v) {  // as the report writes numbers (Python's {:.6g})
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// The snap-load demo, 0.8 s (the snap happens at 0.5 s): three channels.
const std::string& snap_run() {
  static const std::string out = [] {
    const std::string dir = tmp("post_snap");
    const Result r = run_offdyn("run " + src("models/examples/snap_load.json") + " --quiet --t-end 0.8 --out " + dir);
    EXPECT_EQ(r.code, 0) << r.output;
    return dir;
  }();
  return out;
}

// The J-lay pipe in case W1 (vessel heave): static equilibrium and 3 s of
// motion, for ranges.csv.
const std::string& jlay_run() {
  static const std::string out = [] {
    const std::string dir = tmp("post_jlay");
    const Result r = run_offdyn("run " + src("models/jlay/jlay.json") + " --case W1 --quiet --t-end 3 --out " + dir);
    EXPECT_EQ(r.code, 0) << r.output;
    return dir;
  }();
  return out;
}

// Channels of the run's columns: "load.position.z" belongs to "load.position"
// where summary.json's units name that channel.
std::set<std::string> channels_of(const std::string& run) {
  const json units = json::parse(read(run + "/summary.json"))["units"];
  std::set<std::string> out;
  for (const auto& c : read_csv(run + "/timeseries.csv").header) {
    if (c == "time") continue;
    const auto dot = c.rfind('.');
    const std::string head = c.substr(0, dot), comp = c.substr(dot + 1);
    out.insert((comp == "x" || comp == "y" || comp == "z") && units.contains(head) ? head : c);
  }
  return out;
}

// PNG files of the figure size (8 x 4.2 in at 100 dpi) with curves drawn.
void expect_pngs(const std::vector<std::string>& paths) {
  for (const auto& p : paths) {
    const auto [w, h] = png_size(p);
    EXPECT_EQ(w, 800) << p;
    EXPECT_EQ(h, 420) << p;
  }
  // A curve 1 px wide across the axes is ~600 coloured pixels (more with
  // antialiasing); empty axes have none.
  const auto n = coloured_pixels(paths);
  for (std::size_t i = 0; i < n.size(); ++i) EXPECT_GT(n[i], 300) << paths[i];
}

}  // namespace

TEST(Post, PlotsOneFigurePerChannelWithTheCsvData) {
  const std::string run = snap_run(), out = tmp("post_snap_plots");
  const Result r = run_offdyn("plot " + run + " --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  const Csv csv = read_csv(run + "/timeseries.csv");
  const json plots = json::parse(read(out + "/plots.json"));
  const auto channels = channels_of(run);
  ASSERT_EQ(plots["figures"].size(), channels.size());  // no lines: no range graphs
  const json summary = json::parse(read(run + "/summary.json"));
  std::vector<std::string> files;
  for (const auto& f : plots["figures"]) {
    EXPECT_TRUE(channels.count(f["channel"])) << f["channel"];
    files.push_back(out + "/" + f["file"].get<std::string>());
    ASSERT_EQ(f["series"].size(), f["columns"].size());
    for (std::size_t k = 0; k < f["columns"].size(); ++k) {
      const std::string c = f["columns"][k];
      const json& s = f["series"][k];
      const auto& v = csv.col.at(c);
      // The same decimal text parsed by Python and by strtod: the same doubles.
      EXPECT_EQ(s["points"], v.size()) << c;
      EXPECT_EQ(s["first"].get<double>(), v.front()) << c;
      EXPECT_EQ(s["last"].get<double>(), v.back()) << c;
      EXPECT_EQ(s["min"].get<double>(), *std::min_element(v.begin(), v.end())) << c;
      EXPECT_EQ(s["max"].get<double>(), *std::max_element(v.begin(), v.end())) << c;
      // summary.json has the unrounded samples; the CSV keeps 12 digits.
      EXPECT_NEAR(s["max"].get<double>(), summary["channels"][c]["max"].get<double>(),
                  1e-11 * std::abs(summary["channels"][c]["max"].get<double>()) + 1e-300) << c;
    }
  }
  expect_pngs(files);
  EXPECT_EQ(plots["figures"][0]["unit"], "N");  // hoist.tension, labelled with its unit
}

TEST(Post, PlotsTheChannelsAskedForAndSuggestsNames) {
  const std::string run = snap_run(), out = tmp("post_snap_some");
  const Result r = run_offdyn("plot " + run + " --channels hoist.tension,deck.normal_force --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  const json plots = json::parse(read(out + "/plots.json"));
  ASSERT_EQ(plots["figures"].size(), 2u);
  EXPECT_EQ(plots["figures"][1]["channel"], "deck.normal_force");

  const Result bad = run_offdyn("plot " + run + " --channels hoist.tensoin");
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("'hoist.tensoin' is not a channel of this run; did you mean 'hoist.tension'"),
            std::string::npos) << bad.output;
  const Result none = run_offdyn("plot " + testing::TempDir() + "/no_such_run");
  EXPECT_EQ(none.code, 2) << none.output;
  EXPECT_NE(none.output.find("no_such_run' is not a run directory"), std::string::npos) << none.output;
  const Result no_lines = run_offdyn("plot " + run + " --ranges");
  EXPECT_EQ(no_lines.code, 2) << no_lines.output;
  EXPECT_NE(no_lines.output.find("has no ranges.csv"), std::string::npos) << no_lines.output;
}

TEST(Post, SaysWhatIsMissingWithoutMatplotlibPythonOrTheScript) {
  // python3 -S skips site-packages, where Debian's matplotlib lives.
  const std::string wrapper = tmp("python_without_site");
  std::ofstream(wrapper) << "#!/bin/sh\nexec " << OFFDYN_PYTHON_EXE << " -S \"$@\"\n";
  ASSERT_EQ(std::system(("chmod +x " + wrapper).c_str()), 0);
  const Result r = run_offdyn("plot " + snap_run() + " --out " + tmp("post_nompl"),
                          "OFFDYN_PYTHON=" + wrapper + " ");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("apt-get install python3-matplotlib"), std::string::npos) << r.output;
  const Result missing = run_offdyn("plot " + snap_run(), "OFFDYN_PYTHON=/nonexistent/python3 ");
  EXPECT_EQ(missing.code, 2) << missing.output;
  EXPECT_NE(missing.output.find("cannot run the Python interpreter"), std::string::npos) << missing.output;
  const Result no_script = run_offdyn("plot " + snap_run(), "OFFDYN_POST_SCRIPT=/nonexistent/offdyn_post.py ");
  EXPECT_EQ(no_script.code, 2) << no_script.output;
  EXPECT_NE(no_script.output.find("'/nonexistent/offdyn_post.py' is missing"), std::string::npos) << no_script.output;
}

TEST(Post, PartialResultsOfAFailedRunStillPlot) {
  // A run killed mid-write leaves a last row cut short: it is left out.
  const std::string run = tmp("post_partial");
  std::filesystem::create_directories(run);
  const std::string full = read(snap_run() + "/timeseries.csv");
  const std::size_t cut = full.find('\n', full.size() / 2) + 5;  // mid-row
  std::ofstream(run + "/timeseries.csv") << full.substr(0, cut);
  json s = json::parse(read(snap_run() + "/summary.json"));
  s["status"] = "failed";
  std::ofstream(run + "/summary.json") << s.dump();
  const Result r = run_offdyn("plot " + run);
  ASSERT_EQ(r.code, 0) << r.output;
  const json plots = json::parse(read(run + "/plots/plots.json"));
  const long rows = std::count(full.begin(), full.begin() + cut, '\n') - 1;  // less the header
  EXPECT_EQ(plots["rows"], rows);
  EXPECT_EQ(plots["figures"][0]["series"][0]["points"], rows);
}

TEST(Post, RangeGraphsShowTheStaticCurveAndTheBand) {
  const std::string run = jlay_run(), out = tmp("post_jlay_plots");
  const Result r = run_offdyn("plot " + run + " --ranges --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  const Csv ranges = read_csv(run + "/ranges.csv");
  const json plots = json::parse(read(out + "/plots.json"));
  ASSERT_EQ(plots["figures"].size(), 3u);  // tension, bending moment, von Mises of the one line
  const std::map<std::string, std::string> unit = {{"tension", "N"}, {"bending_moment", "N m"}, {"von_mises", "Pa"}};
  std::vector<std::string> files;
  for (const auto& f : plots["figures"]) {
    const std::string q = f["channel"].get<std::string>().substr(5);  // "pipe."
    files.push_back(out + "/" + f["file"].get<std::string>());
    EXPECT_EQ(f["unit"], unit.at(q));
    std::map<std::string, std::vector<double>> kind;  // ranges.csv rows of the line, by kind
    for (std::size_t i = 0; i < ranges.cells.size(); ++i)
      if (ranges.cells[i][0] == "pipe") kind[ranges.cells[i][1]].push_back(ranges.col.at(q)[i]);
    for (const auto& s : f["series"]) {
      const std::string label = s["label"];
      const std::string k = label.substr(0, label.find(' '));  // "end t=1" -> "end"
      ASSERT_TRUE(kind.count(k)) << label;
      const auto& v = kind[k];
      EXPECT_EQ(s["points"], v.size()) << label;
      EXPECT_EQ(s["min"].get<double>(), *std::min_element(v.begin(), v.end())) << q << ' ' << label;
      EXPECT_EQ(s["max"].get<double>(), *std::max_element(v.begin(), v.end())) << q << ' ' << label;
    }
    EXPECT_EQ(f["series"].size(), 4u);  // min, max, static, end
  }
  expect_pngs(files);
}

TEST(Post, ReportHoldsSettingsSummaryTimesOfExtremesAndPlots) {
  const std::string run = jlay_run();
  const Result r = run_offdyn("report " + run);
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string page = read(run + "/report.html");
  const json summary = json::parse(read(run + "/summary.json"));
  const Csv csv = read_csv(run + "/timeseries.csv");
  EXPECT_NE(page.find("<h1>jlay, case W1</h1>"), std::string::npos);
  EXPECT_NE(page.find(summary["stages"][1]["solver"].get<std::string>()), std::string::npos);
  for (const auto& [c, s] : summary["channels"].items()) {
    // The row of the column: min, its time, max, its time, mean, each extreme
    // at its first sample, found here from the CSV.
    const auto& v = csv.col.at(c);
    const auto lo = std::min_element(v.begin(), v.end()), hi = std::max_element(v.begin(), v.end());
    const auto& t = csv.col.at("time");
    const json& units = summary["units"];
    const std::string unit = units.contains(c) ? units[c] : units[c.substr(0, c.rfind('.'))];
    const std::string row = "<td>" + c + "</td><td>" + unit +
                            "</td><td>" + g6(*lo) + "</td><td>" + g6(t[lo - v.begin()]) + "</td><td>" + g6(*hi) +
                            "</td><td>" + g6(t[hi - v.begin()]) + "</td>";
    EXPECT_NE(page.find(row), std::string::npos) << row;
    EXPECT_NE(page.find("<td>" + g6(s["max"].get<double>()) + "</td>"), std::string::npos) << c;
  }
  EXPECT_NE(page.find("<h2>Static results</h2>"), std::string::npos);
  EXPECT_NE(page.find("<td>iterations</td><td>" + std::to_string(summary["stages"][0]["iterations"].get<int>())),
            std::string::npos);
  const json plots = json::parse(read(run + "/plots/plots.json"));
  std::size_t images = 0;
  for (std::size_t at = 0; (at = page.find("src='data:image/png;base64,iVBORw0KGgo", at)) != std::string::npos; ++at)
    ++images;  // "iVBORw0KGgo": the PNG signature in base64
  EXPECT_EQ(images, plots["figures"].size());
  EXPECT_EQ(images, channels_of(run).size() + 3);  // time histories and three range graphs
  EXPECT_EQ(page.find("src='http"), std::string::npos);  // self-contained
}

TEST(Post, RaoCheckPlotsTheTable) {
  const std::string out = tmp("post_rao");
  const Result r = run_offdyn("rao " + src("models/examples/vessel_rao.json") + " --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto [w, h] = png_size(out + "/rao_check.png");
  EXPECT_EQ(w, 720);   // 10 in at 72 dpi
  EXPECT_EQ(h, 1116);  // six DOFs of 2.5 in, and 0.5 in
  EXPECT_GT(coloured_pixels({out + "/rao_check.png"}).at(0), 5000);  // 12 panels of 7 headings
}

// The report in a browser (headless Chromium, Debian's `chromium`): every
// embedded plot decodes as an 800 x 420 image (their natural sizes read by
// a script appended to a copy of the page, written into the DOM that
// Chromium dumps), the page logs nothing to the console (Chromium writes
// console messages to its log as CONSOLE lines), and a screenshot shows the
// plots' coloured curves.
TEST(Post, ReportRendersInHeadlessChromium) {
  if (std::system("command -v chromium > /dev/null 2>&1") != 0) GTEST_SKIP() << "no chromium (scripts/install-deps.sh)";
  const std::string run = snap_run();
  const Result r = run_offdyn("report " + run);
  ASSERT_EQ(r.code, 0) << r.output;
  const std::size_t plots = json::parse(read(run + "/plots/plots.json"))["figures"].size();
  std::string page = read(run + "/report.html");
  const std::string probe = run + "/report_probe.html";
  page.replace(page.rfind("</body>"), 7,
               "<script>addEventListener('load', () => document.body.setAttribute('data-images', "
               "[...document.images].map(i => i.naturalWidth + 'x' + i.naturalHeight).join(',')));</script></body>");
  std::ofstream(probe) << page;
  const std::string chrome = "timeout 120 chromium --headless --no-sandbox --disable-gpu --hide-scrollbars "
                             "--user-data-dir=" + tmp("chromium_profile") + " ";
  const std::string dom = tmp("report_dom"), log = tmp("report_console");
  ASSERT_EQ(std::system((chrome + "--enable-logging=stderr --v=0 --virtual-time-budget=5000 --dump-dom file://" +
                         probe + " > " + dom + " 2> " + log).c_str()), 0) << read(log);
  const std::string d = read(dom);
  const auto at = d.find("data-images=\"");
  ASSERT_NE(at, std::string::npos) << "the page's load event did not run";
  const std::string sizes = d.substr(at + 13, d.find('"', at + 13) - at - 13);
  std::string expected;
  for (std::size_t i = 0; i < plots; ++i) expected += i ? ",800x420" : "800x420";
  EXPECT_EQ(sizes, expected);  // a broken image has natural size 0x0
  EXPECT_EQ(read(log).find("CONSOLE"), std::string::npos) << read(log);
  const std::string shot = tmp("report_shot") + ".png";
  ASSERT_EQ(std::system((chrome + "--window-size=1000,2500 --screenshot=" + shot + " file://" + run +
                         "/report.html > /dev/null 2>&1").c_str()), 0);
  EXPECT_EQ(png_size(shot), std::make_pair(1000, 2500));
  // A curve 1 px wide across a plot is ~600 coloured pixels; the page around the plots is grey.
  EXPECT_GT(coloured_pixels({shot}).at(0), long(300 * plots));
}
