// The checkpoint states list every member once (scenario/run_state.hpp, analysis/recorder.hpp):
// a member added to a state and not to its list must fail here, not vanish on --resume.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "analysis/recorder.hpp"
#include "core/error.hpp"
#include "core/field_count.hpp"
#include "scenario/run_state.hpp"
#include "support/refusal.hpp"

namespace talus {
namespace {

using nlohmann::json;

TEST(RunState, EveryMemberOfTheJsonStatesIsWritten) {
  EXPECT_EQ(json(PlainRunState{}).size(), aggregate_member_count<PlainRunState>());
  EXPECT_EQ(json(FlumeRunState{}).size(), aggregate_member_count<FlumeRunState>());
  EXPECT_EQ(json(SegmentTotals{}).size(), aggregate_member_count<SegmentTotals>());
  EXPECT_EQ(json(SnapshotSeries::State{}).size(), aggregate_member_count<SnapshotSeries::State>());
}

struct CountMembers {
  std::size_t& n;
  template <class T>
  void operator()(const T&) const {
    ++n;
  }
};

TEST(RunState, EveryMemberOfTheRecorderStateIsSaved) {
  std::size_t n = 0;
  const analysis::FlumeSample sample{};
  const analysis::RecorderState state{};
  analysis::FlumeSample::members(sample, CountMembers{n});
  EXPECT_EQ(n, aggregate_member_count<analysis::FlumeSample>());
  n = 0;
  analysis::RecorderState::members(state, CountMembers{n});
  EXPECT_EQ(n, aggregate_member_count<analysis::RecorderState>());
}

// Over MPI ranks rank 0 measures and sends each sample to the others (FlumeRun::sample): every
// member arrives with its bits, and a cut message is refused.
TEST(RunState, FlumeSampleRoundTripsThroughBytes) {
  analysis::FlumeSample s;
  s.stage = "after_impact";
  s.time = 1.25;
  s.after_release = -0.1;
  s.step = 250001;
  s.ke_translational = 0.1 + 0.2;  // not a short decimal: the bits must travel, not a rounding
  s.u.count = 7;
  s.u.max_speed = 2.5;
  s.front = {0.75, std::nextafter(1.5, 2.0), 12};
  s.mass.crossed = -1e-300;
  s.barrier_force = {1, -2, 3};
  s.stations = {{3, 0.02, 1.1}, {0, 0, 0}};
  const std::string bytes = analysis::sample_bytes(s);
  const analysis::FlumeSample back = analysis::sample_from_bytes(bytes);
  EXPECT_EQ(analysis::sample_bytes(back), bytes);
  EXPECT_EQ(back.stage, s.stage);
  EXPECT_EQ(back.step, s.step);
  EXPECT_EQ(back.ke_translational, s.ke_translational);
  EXPECT_EQ(back.front.velocity, s.front.velocity);
  EXPECT_EQ(back.mass.crossed, s.mass.crossed);
  ASSERT_EQ(back.stations.size(), 2u);
  EXPECT_EQ(back.stations[0].depth, 0.02);
  EXPECT_THROW(analysis::sample_from_bytes(bytes.substr(0, bytes.size() - 9)), InputError);
}

TEST(RunState, MemberCountSeesAnAddedMember) {
  struct Two {
    int a;
    std::string b;
  };
  struct Three {
    int a;
    std::string b;
    json c;
  };
  EXPECT_EQ(aggregate_member_count<Two>(), 2u);
  EXPECT_EQ(aggregate_member_count<Three>(), 3u);
}

TEST(RunState, FlumeStateRoundTripsThroughJson) {
  FlumeRunState s;
  s.phase = "flow";
  s.stage = "after_impact";
  s.stages["settle_end_s"] = 1.25;
  s.settled_state = "out/settled_state.csv";
  s.bulk_density_kg_m3 = 1532.5;
  s.mass_in_kg = 3.5;
  s.clock_offset_s = 1.25;
  s.step_offset = 250000;
  s.in_flow = true;
  s.last_sample_time_s = 2.5;
  s.snapshots = {3, {{0.0, "vtk/particles_000000.vtp"}}, {{0.0, "vtk/walls_000000.vtp"}}};
  s.pictures = {"pictures/settled.png"};
  s.events_done = {true, false};
  s.earlier_segments.segments = 2;
  s.earlier_segments.timers_s[0] = 4.5;
  const json j = s;
  EXPECT_EQ(json(j.get<FlumeRunState>()), j);
}

TEST(RunState, ForeignRunnerStateIsRefusedNamingTheKey) {
  json j = PlainRunState{};
  j.erase("timeseries_bytes");
  talus::test_support::expect_refused<InputError>(
      [&] { runner_state_from<PlainRunState>(j, "out/checkpoint.bin"); },
      {"out/checkpoint.bin", "timeseries_bytes"}, "a runner state without timeseries_bytes was accepted");
}

}  // namespace
}  // namespace talus
