// Fuzz target: what `talus report` reads of a sweep's folder (study/report.hpp): study.json,
// a case's summary.json, its timeseries.csv or deadzone_*.csv, and a chute case's final_state.csv
// through Fig. 5's velocity profile. Every reader gets the same bytes: each refuses the others'
// files at once, and one corpus serves all of them.
#include <cmath>

#include "core/error.hpp"
#include "fuzz_common.hpp"
#include "study/report.hpp"
#include "study/study.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = talus::fuzz::as_text(data, size);
  using namespace talus::study;
  try {
    const StudyPlan plan = parse_study_plan(text, "study.json");
    for (const auto& c : plan.cases)
      if (c.name.empty() || folder_name(c.name) != c.name)
        talus::fuzz::broken("a case name that is no folder name");
  } catch (const talus::InputError& e) {
    talus::fuzz::refused(e);
  }
  try {
    parse_case_summary(text, "summary.json");
  } catch (const talus::InputError& e) {
    talus::fuzz::refused(e);
  }
  try {
    const CaseTable t = parse_case_table(text, "timeseries.csv");
    for (const auto& row : t.rows)
      if (row.size() != t.cols.size()) talus::fuzz::broken("a row without one value a column");
    if (!t.cols.empty()) t.column(t.cols.front());
  } catch (const talus::InputError& e) {
    talus::fuzz::refused(e);
  }
  try {
    double d = 0;
    const auto points = chute_velocity_profile(talus::io::parse_particles_csv(text, "final_state.csv"), d);
    if (!points.empty() && !(d > 0)) talus::fuzz::broken("a profile without a diameter");
  } catch (const talus::InputError& e) {
    talus::fuzz::refused(e);
  }
  return 0;
}
