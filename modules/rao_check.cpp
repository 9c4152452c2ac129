#include "modules/rao_check.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <ostream>
#include <sstream>

#include "modules/rao_table.hpp"

namespace offdyn {
namespace {

constexpr double kDeg = 180 / M_PI;
const char* const kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};

struct Panel {
  std::string title, ylabel;
  std::vector<std::vector<std::pair<double, double>>> lines;  // per heading: (period, value)
};

// One panel of the plot: axes with ticks, one polyline per heading.
void draw(std::ostringstream& o, const Panel& p, double x0, double y0, double w, double h) {
  double xmin = INFINITY, xmax = -INFINITY, ymin = INFINITY, ymax = -INFINITY;
  for (const auto& l : p.lines)
    for (const auto& [x, y] : l) xmin = std::min(xmin, x), xmax = std::max(xmax, x), ymin = std::min(ymin, y), ymax = std::max(ymax, y);
  if (!(ymax > ymin)) ymax = ymin + 1;
  const double pad = 0.05 * (ymax - ymin);
  ymin -= pad, ymax += pad;
  auto X = [&](double x) { return x0 + 50 + (x - xmin) / (xmax - xmin) * (w - 60); };
  auto Y = [&](double y) { return y0 + h - 30 - (y - ymin) / (ymax - ymin) * (h - 55); };
  o << "<rect x='" << X(xmin) << "' y='" << Y(ymax) << "' width='" << X(xmax) - X(xmin) << "' height='"
    << Y(ymin) - Y(ymax) << "' fill='none' stroke='#444'/>\n";
  o << "<text x='" << x0 + w / 2 << "' y='" << y0 + 16 << "' text-anchor='middle' font-size='13'>" << p.title << "</text>\n";
  for (int i = 0; i <= 4; ++i) {
    const double xv = xmin + i * (xmax - xmin) / 4, yv = ymin + i * (ymax - ymin) / 4;
    o << "<text x='" << X(xv) << "' y='" << Y(ymin) + 14 << "' text-anchor='middle' font-size='10'>" << std::round(xv * 10) / 10 << "</text>\n";
    o << "<text x='" << X(xmin) - 4 << "' y='" << Y(yv) + 3 << "' text-anchor='end' font-size='10'>" << std::round(yv * 100) / 100 << "</text>\n";
  }
  o << "<text x='" << x0 + w / 2 << "' y='" << y0 + h - 2 << "' text-anchor='middle' font-size='10'>period [s]</text>\n";
  o << "<text x='" << x0 + 10 << "' y='" << y0 + h / 2 << "' font-size='10' transform='rotate(-90 " << x0 + 10 << ' '
    << y0 + h / 2 << ")' text-anchor='middle'>" << p.ylabel << "</text>\n";
  for (std::size_t k = 0; k < p.lines.size(); ++k) {
    o << "<polyline fill='none' stroke='" << kColours[k % 10] << "' points='";
    char buf[48];
    for (const auto& [x, y] : p.lines[k]) {
      std::snprintf(buf, sizeof buf, "%.1f,%.1f ", X(x), Y(y));
      o << buf;
    }
    o << "'/>\n";
  }
}

}  // namespace

int write_rao_check(const std::filesystem::path& file, const json& conventions,
                    const std::filesystem::path& out_dir, std::ostream& log) {
  Diagnostics diag;
  const auto table = RaoTable::read(file, conventions, "", diag);
  if (!table) {
    for (const auto& d : diag.items())
      log << file.string() << ": error: " << d.message << (d.found.empty() ? "" : " (found " + d.found + ")")
          << (d.expected.empty() ? "" : "; expected " + d.expected) << '\n';
    return 2;
  }
  std::filesystem::create_directories(out_dir);
  const auto& w = table->frequencies();
  const auto& heads = table->headings();
  const double Tmin = 2 * M_PI / w.back(), Tmax = 2 * M_PI / w.front();
  const int n = 150;  // samples per curve
  std::ofstream csv(out_dir / "rao_check.csv");
  csv << "period,omega,heading_deg";
  for (int d = 0; d < 6; ++d)
    if (table->has(d)) csv << ',' << RaoTable::kDofs[d] << "_amplitude," << RaoTable::kDofs[d] << "_phase_lead_deg";
  csv << '\n';
  std::vector<Panel> panels;
  for (int d = 0; d < 6; ++d) {
    if (!table->has(d)) continue;
    const bool rot = d >= 3;
    panels.push_back({std::string(RaoTable::kDofs[d]) + " amplitude", rot ? "deg/m" : "m/m", {}});
    panels.push_back({std::string(RaoTable::kDofs[d]) + " phase lead", "deg", {}});
  }
  for (std::size_t h = 0; h < heads.size(); ++h) {
    for (auto& p : panels) p.lines.emplace_back();
    for (int i = 0; i <= n; ++i) {
      const double T = Tmin + (Tmax - Tmin) * i / n, om = 2 * M_PI / T;
      csv << T << ',' << om << ',' << heads[h] * kDeg;
      int k = 0;
      for (int d = 0; d < 6; ++d) {
        if (!table->has(d)) continue;
        const RaoSample s = table->sample(d, om, heads[h]);
        const double amp = d >= 3 ? s.amplitude * kDeg : s.amplitude;
        const double ph = std::remainder(s.phase, 2 * M_PI) * kDeg;
        csv << ',' << amp << ',' << ph;
        panels[k++].lines.back().push_back({T, amp});
        panels[k++].lines.back().push_back({T, ph});
      }
      csv << '\n';
    }
  }
  const double W = 420, H = 220;
  const int rows = int(panels.size() / 2);
  std::ostringstream o;
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << 2 * W << "' height='" << rows * H + 40
    << "' font-family='sans-serif'>\n<rect width='100%' height='100%' fill='white'/>\n";
  for (std::size_t i = 0; i < panels.size(); ++i) draw(o, panels[i], (i % 2) * W, (i / 2) * H, W, H);
  for (std::size_t h = 0; h < heads.size(); ++h)
    o << "<text x='" << 10 + 70 * h << "' y='" << rows * H + 25 << "' font-size='11' fill='" << kColours[h % 10]
      << "'>" << std::round(heads[h] * kDeg) << " deg</text>\n";
  o << "</svg>\n";
  std::ofstream(out_dir / "rao_check.svg") << o.str();
  log << "wrote " << (out_dir / "rao_check.csv").string() << " and " << (out_dir / "rao_check.svg").string() << " ("
      << heads.size() << " headings, periods " << Tmin << " to " << Tmax << " s)\n";
  return 0;
}

}  // namespace offdyn
