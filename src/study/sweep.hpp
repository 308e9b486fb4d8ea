#pragma once
/// Runs the cases of a study, several at once, each as its own `talus run` process writing into
/// DIR/cases/<name>/, so that a crash of one case (or of the machine) harms nothing else. The
/// state of a sweep is the state of its case folders, and each folder's summary.json is written
/// last and atomically: after a kill -9 the same command skips finished cases, resumes stopped
/// ones from their checkpoint, and restarts the rest.
#include <filesystem>
#include <string>

#include "io/config.hpp"
#include "study/study.hpp"

namespace talus::study {

struct SweepOptions {
  std::filesystem::path out = "study";
  int jobs = 0;   // cases at once; 0: the study's `jobs`
  int cores = 0;  // cores to fill; 0: all of this machine's
  bool retry_failed = false;
  bool progress = true;         // status table on stderr
  std::filesystem::path talus;  // the executable to run cases with (this one)
};

enum class CaseState { pending, running, done, failed, stopped };

struct SweepResult {
  int done = 0, failed = 0, skipped = 0;
  // stopped by a signal (the sweep's or their own: SIGINT, SIGTERM, SIGHUP, SIGKILL), or not
  // started because the sweep was stopped: the next sweep resumes or restarts them
  int stopped = 0;
};

/// Runs (or resumes) the study, its derived controls included. Throws ConfigError before anything
/// runs if any case is invalid. Flume cases that fill their hopper alike share one settled packing
/// (when the study's share_settled_state holds, the default): the first of them settles and saves
/// it, the others start from its settled_state.csv once it exists, as the paper's cases did.
SweepResult run_sweep(Study study, const SweepOptions& opt);

/// The part of a flume configuration that decides its settled hopper (the structure, the flow
/// stages and the outputs set to defaults): cases with equal signatures can share one packing.
std::string fill_signature(const config::RunConfig& cfg);

/// Whether a field of config::Flume decides the settled hopper (it stays in fill_signature) or
/// not (fill_signature sets it to its default).
enum class FillRole { decides, ignored };

/// Calls visit(&config::Flume::field, role) once for every field of config::Flume, in declaration
/// order: the one place that says which fields decide the settled hopper. A field added to
/// config::Flume fails the build (the static_assert in sweep.cpp) until it is listed here.
///
/// What decides the hopper is what the fill and settle stages read (scenario/flume.cpp,
/// plan_flume's `fill` RunConfig): the grains and their number, the walls' material, gravity's
/// magnitude, the hopper's size, the fill's solid fraction and friction, the settling test and
/// a packing given instead of a fill. Ignored are the structure and the channel past the gate,
/// the slope and the stages after the settle, and the measurements: the gate stays closed until
/// the tilt, so no grain of the fill reaches anything downstream of it. (Those fields do move the
/// fill's far walls and the domain's downstream end; the paper shares one packing between all of
/// its structures, Ng et al. 2017, and so does a study.)
template <class Visit>
constexpr void for_each_flume_field(Visit&& visit) {
  using F = config::Flume;
  using enum FillRole;
  visit(&F::material, decides);
  visit(&F::wall_material, decides);  // the friction of the hopper's walls
  visit(&F::particles, decides);
  visit(&F::radius, decides);
  visit(&F::slope_deg, ignored);  // the fill falls along -z, the slope comes with the tilt
  visit(&F::gravity, decides);
  visit(&F::width, decides);
  visit(&F::hopper_length, decides);
  visit(&F::hopper_volume, decides);
  visit(&F::gate_to_barrier, ignored);
  visit(&F::channel_after_barrier, ignored);
  visit(&F::barrier_height, ignored);
  visit(&F::barrier_orientation, ignored);
  visit(&F::deflector_angle_deg, ignored);
  visit(&F::deflector_length, ignored);
  visit(&F::deflector_horizontal_length, ignored);
  visit(&F::effective_height, ignored);
  visit(&F::fill_solid_fraction, decides);
  visit(&F::fill_friction, decides);
  visit(&F::fill_rolling_friction, decides);
  visit(&F::settle_ke_per_particle, decides);  // when the settle ends
  visit(&F::settle_max_time, decides);         // when an unsettled bed is given up on
  visit(&F::tilt_duration, ignored);
  visit(&F::tilt_hold, ignored);
  visit(&F::run_after_impact, ignored);
  visit(&F::max_flow_time, ignored);
  visit(&F::flow_duration, ignored);
  visit(&F::settled_state, decides);  // a packing given instead of a fill
  visit(&F::region_u_length, ignored);
  visit(&F::region_u_offset, ignored);
  visit(&F::region_d_length, ignored);
  visit(&F::region_d_offset, ignored);
  visit(&F::front_fraction, ignored);
  visit(&F::depth_solid_fraction, ignored);
  visit(&F::deadzone_speed, ignored);
  visit(&F::deadzone_times, ignored);
  visit(&F::picture_times, ignored);
  visit(&F::animation_interval, ignored);
  visit(&F::stations, ignored);
  visit(&F::plots, ignored);
}

/// The state of one case folder as a rerun sees it: done (summary.json says completed and the
/// case's config is unchanged), failed (summary.json or failed.json says so), stopped (a
/// checkpoint to resume from) or pending.
CaseState case_state(const std::filesystem::path& dir, const std::string& case_toml);

}  // namespace talus::study
