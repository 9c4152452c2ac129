#include "modules/rao_check.hpp"

#include <cmath>
#include <fstream>
#include <ostream>

#include "modules/rao_table.hpp"

namespace offdyn {
namespace {

constexpr double kDeg = 180 / M_PI;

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
  for (std::size_t h = 0; h < heads.size(); ++h) {
    for (int i = 0; i <= n; ++i) {
      const double T = Tmin + (Tmax - Tmin) * i / n, om = 2 * M_PI / T;
      csv << T << ',' << om << ',' << heads[h] * kDeg;
      for (int d = 0; d < 6; ++d) {
        if (!table->has(d)) continue;
        const RaoSample s = table->sample(d, om, heads[h]);
        const double amp = d >= 3 ? s.amplitude * kDeg : s.amplitude;
        const double ph = std::remainder(s.phase, 2 * M_PI) * kDeg;
        csv << ',' << amp << ',' << ph;
      }
      csv << '\n';
    }
  }
  log << "wrote " << (out_dir / "rao_check.csv").string() << " (" << heads.size() << " headings, periods " << Tmin
      << " to " << Tmax << " s)\n";
  return 0;
}

}  // namespace offdyn
