#pragma once
/// `talus report DIR`: from the case folders of a sweep, the paper's comparisons (Ng et al. 2017;
/// docs/study.md): E/E_c in region U (Fig. 6), deadzone surfaces (Fig. 8), the peak
/// overflow velocity ratio against L/h (Fig. 9), the reduction factor k against R_c/h (Fig. 10),
/// the chute's normalised velocity profiles (Fig. 5), and a table of every case. Figures are
/// PNG and SVG through gnuplot; the report is Markdown and one self-contained HTML page, each
/// figure beside the paper's finding and a plain statement of where the result agrees.
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/csv_reader.hpp"
#include "io/particle_csv.hpp"

namespace talus::study {

struct ReportResult {
  std::filesystem::path dir;           // DIR/report
  std::vector<std::string> figures;    // drawn (base names)
  std::vector<std::string> not_drawn;  // with the reason
  std::vector<std::string> missing;    // cases without results
};

/// Throws InputError when DIR holds no sweep (no study.json), or when a file of it that is there is
/// damaged (study.json, a case's summary.json, timeseries.csv, deadzone_*.csv, final_state.csv):
/// the message names the file, the field or line, the value and what was expected. A case whose
/// files are missing is listed as missing, not refused.
ReportResult write_report(const std::filesystem::path& study_dir);

// ---- the sweep's files as the report reads them, from their bytes (`file` names them in
// messages); each throws InputError naming the file, the field, the value and what was expected.

/// One case of study.json.
struct PlannedCase {
  std::string name;  // its folder under cases/
  std::string role = "case", control_of;
  std::map<std::string, std::string> controls;  // kind ("same_effective_height", ...) -> case
  std::string replicate_of;                     // with replicates: the case it realises
  int replicate = 0;                            // 1..N, 0 without replicates
};
/// study.json as `talus sweep` writes it (the fields the report reads).
struct StudyPlan {
  std::string name = "?";
  std::vector<PlannedCase> cases;
};
StudyPlan parse_study_plan(std::string_view text, const std::string& file);

/// A case's summary.json: an object whose "status" is a string, "geometry" an object (its
/// "deflector" a boolean) and whose numbers the report reads are numbers or null (NaN).
nlohmann::json parse_case_summary(std::string_view text, const std::string& file);

/// A CSV a case writes (timeseries.csv, deadzone_*.csv): a header of column names, then rows of as
/// many cells; a cell that is not a number (text, empty, "nan") reads as NaN (io/csv_reader).
using CaseTable = io::CsvTable;
inline CaseTable parse_case_table(std::string_view text, const std::string& file) {
  return io::parse_csv_table(text, file);
}

/// Fig. 5's profile of a chute case from its final particles: the mean v_x in bins one largest
/// diameter thick from z = 0 (particles exactly at rest, the fixed base, left out; bins of at least 3
/// particles), as (v_x / max v_x, height / bed top) from the bottom up. Empty when there is nothing
/// to draw; `diameter` is set to the largest diameter.
std::vector<std::pair<double, double>> chute_velocity_profile(const std::vector<io::CsvParticle>& particles,
                                                              double& diameter);

}  // namespace talus::study
