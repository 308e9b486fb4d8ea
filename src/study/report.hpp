#pragma once
/// `talus report DIR`: from the case folders of a sweep, the paper's comparisons (Ng et al. 2017;
/// ../shared/study/STUDY.md): E/E_c in region U (Fig. 6), deadzone surfaces (Fig. 8), the peak
/// overflow velocity ratio against L/h (Fig. 9), the reduction factor k against R_c/h (Fig. 10),
/// the chute's normalised velocity profiles (Fig. 5), and a table of every case. Figures are
/// PNG and SVG through gnuplot; the report is Markdown and one self-contained HTML page, each
/// figure beside the paper's finding and a plain statement of where the result agrees.
#include <filesystem>
#include <string>
#include <vector>

namespace talus::study {

struct ReportResult {
  std::filesystem::path dir;            // DIR/report
  std::vector<std::string> figures;     // drawn (base names)
  std::vector<std::string> not_drawn;   // with the reason
  std::vector<std::string> missing;     // cases without results
};

/// Throws Error when DIR holds no sweep (no study.json).
ReportResult write_report(const std::filesystem::path& study_dir);

}  // namespace talus::study
