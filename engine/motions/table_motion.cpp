// `table`: a scalar motion interpolated in a table of (t, value) pairs, inline
// or from a CSV file. Linear or natural cubic spline; held constant outside.
#include <fstream>
#include <sstream>

#include "engine/model_builder.hpp"
#include "engine/motions/motions.hpp"

namespace offdyn {
namespace {

class TableMotion : public Motion {
 public:
  std::vector<double> t, f, m;  // m: second derivatives of the spline (empty: linear)

  bool is_pose() const override { return false; }
  ScalarSample scalar(double x) const override {
    if (x <= t.front()) return {f.front(), 0, 0};
    if (x >= t.back()) return {f.back(), 0, 0};
    const std::size_t i = std::upper_bound(t.begin(), t.end(), x) - t.begin() - 1;
    const double h = t[i + 1] - t[i];
    if (m.empty()) return {f[i] + (f[i + 1] - f[i]) * (x - t[i]) / h, (f[i + 1] - f[i]) / h, 0};
    const double a = (t[i + 1] - x) / h, bb = (x - t[i]) / h;
    const double v = a * f[i] + bb * f[i + 1] + ((a * a * a - a) * m[i] + (bb * bb * bb - bb) * m[i + 1]) * h * h / 6;
    const double d = (f[i + 1] - f[i]) / h - (3 * a * a - 1) * h * m[i] / 6 + (3 * bb * bb - 1) * h * m[i + 1] / 6;
    return {v, d, a * m[i] + bb * m[i + 1]};
  }

  void make_spline() {  // natural cubic spline: tridiagonal solve for m
    const std::size_t n = t.size();
    m.assign(n, 0.0);
    if (n < 3) return;
    std::vector<double> c(n, 0.0), d(n, 0.0);
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const double h0 = t[i] - t[i - 1], h1 = t[i + 1] - t[i];
      const double rhs = 6 * ((f[i + 1] - f[i]) / h1 - (f[i] - f[i - 1]) / h0);
      const double diag = 2 * (h0 + h1) - h0 * c[i - 1];
      c[i] = h1 / diag;
      d[i] = (rhs - h0 * d[i - 1]) / diag;
    }
    for (std::size_t i = n - 2; i >= 1; --i) m[i] = d[i] - c[i] * m[i + 1];
  }
};

bool read_csv(const std::string& path, std::vector<double>& t, std::vector<double>& f,
              std::string& err) {
  std::ifstream in(path);
  if (!in) {
    err = "cannot open table file '" + path + "'";
    return false;
  }
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty() || line[0] == '#') continue;
    for (char& c : line)
      if (c == ',' || c == ';' || c == '\t') c = ' ';
    std::istringstream ss(line);
    double a, b;
    if (!(ss >> a >> b)) {
      if (t.empty()) continue;  // a header line
      err = path + ": line " + std::to_string(n) + " is not 'time, value'";
      return false;
    }
    t.push_back(a);
    f.push_back(b);
  }
  return true;
}

void build(const ParamReader& r, ModelBuilder& b) {
  auto m = std::make_unique<TableMotion>();
  if (r.has("file") == r.has("points")) {
    r.error("", "give exactly one of 'file' and 'points'", "", "a CSV file or inline [[t, value], ...]");
  } else if (r.has("file")) {
    std::string err;
    if (!read_csv(b.resolve_file(r.str("file")).string(), m->t, m->f, err)) r.error("file", err);
  } else {
    const json& pts = r.raw("points");
    for (std::size_t i = 0; pts.is_array() && i < pts.size(); ++i) {
      double a = 0, v = 0;
      std::string err;
      if (!pts[i].is_array() || pts[i].size() != 2 || !r.parameters().to_number(pts[i][0], a, err) ||
          !r.parameters().to_number(pts[i][1], v, err)) {
        r.error("points", "entry " + std::to_string(i) + " is not [t, value]", short_dump(pts[i]), "[t, value]");
        continue;
      }
      m->t.push_back(a);
      m->f.push_back(v);
    }
  }
  if (m->t.size() < 2) {
    r.error("", "a table needs at least 2 rows", std::to_string(m->t.size()), ">= 2 rows");
    m->t = {0, 1};
    m->f = {0, 0};
  }
  for (std::size_t i = 1; i < m->t.size(); ++i)
    if (!(m->t[i] > m->t[i - 1])) {
      r.error("", "table times must increase", "t = " + std::to_string(m->t[i]) + " after " + std::to_string(m->t[i - 1]),
              "strictly increasing times");
      break;
    }
  if (r.str("interpolation") == "cubic") m->make_spline();
  b.add_motion(r, std::move(m));
}

}  // namespace

void register_table_motion(Registry& reg) {
  TypeInfo t;
  t.name = "table";
  t.category = Category::Motion;
  t.summary = "scalar motion interpolated in (t, value) rows; held constant outside the table";
  t.params = {
      param("file", PType::String, "CSV file: columns time, value (header and # comments allowed); relative to the scene"),
      param("points", PType::Any, "inline rows [[t, value], ...] (instead of file)"),
      param("interpolation", PType::Choice, "linear, or natural cubic spline (continuous rate and acceleration)")
          .one_of({"linear", "cubic"}).def("linear")};
  t.build = build;
  reg.add(std::move(t));
}

}  // namespace offdyn
