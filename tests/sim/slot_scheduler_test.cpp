// SlotScheduler on a generated 2-house x 4-episode dataset (houses A and B): which episode each refill
// starts (loaded scenes first, or strictly in order), how often scenes are loaded and released, the three
// kinds of episodes that cannot start, cycling, and Restart.
#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "src/sim/batch_simulator.h"
#include "src/sim/slot_scheduler.h"
#include "src/sim/step.h"
#include "tests/sim/sim_fixture.h"

namespace bn {
namespace {

// A ScenePool that counts loads and releases and can refuse one scene.
class CountingScenes final : public SceneSource {
 public:
  Result<const SceneResources*> Acquire(const std::string& scene_id, const std::string& path) override {
    if (scene_id == refuse) return NotFound("refused " + scene_id);
    if (!pool_.Loaded(scene_id)) loads[scene_id]++;
    return pool_.Acquire(scene_id, path);
  }
  bool Loaded(const std::string& scene_id) const override { return pool_.Loaded(scene_id); }
  void Release(const std::string& scene_id) override {
    releases[scene_id]++;
    pool_.Release(scene_id);
  }

  std::string refuse;
  std::map<std::string, int> loads, releases;

 private:
  ScenePool pool_{NavMeshSettings{}};
};

class SlotSchedulerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    episodes_ = bn::testing::TwoHouseEpisodes();
    ASSERT_EQ(episodes_.size(), 8u);
    a_ = episodes_[0].spec.scene_id;
    b_ = episodes_[4].spec.scene_id;
    ASSERT_NE(a_, b_);
    ASSERT_EQ(episodes_[3].spec.scene_id, a_);
  }

  std::unique_ptr<BatchSimulator> Sim(int slots) { return bn::testing::SmallSimulator(slots); }

  // Runs the scheduler to the end, every episode calling STOP at once; returns the episodes in start order.
  // Stops after max_starts starts (for cycling).
  std::vector<int64_t> Run(SlotScheduler& scheduler, BatchSimulator& sim, size_t max_starts = 100) {
    std::vector<int64_t> started;
    std::vector<Action> stop(static_cast<size_t>(sim.num_slots()), Action::kStop);
    while ((scheduler.HasNext() || scheduler.AnyRunning()) && started.size() < max_starts) {
      const int64_t before = scheduler.started();
      std::vector<EpisodeStartError> step_errors;
      const Status s = scheduler.Refill(sim, nullptr, nullptr, nullptr, &step_errors);
      EXPECT_TRUE(s.ok()) << s.ToString();
      if (!s.ok()) break;
      errors.insert(errors.end(), step_errors.begin(), step_errors.end());
      // Every episode ends after one step, so the slots that run now all started in this refill.
      int64_t now_started = 0;
      for (int slot = 0; slot < sim.num_slots(); ++slot) {
        if (scheduler.episode(slot) < 0) continue;
        started.push_back(scheduler.episode(slot));
        ++now_started;
      }
      EXPECT_EQ(scheduler.started() - before, now_started);
      StepBatch(sim, nullptr, stop.data(), ActionSource::kCaller, nullptr);
      for (int slot : sim.finished()) scheduler.Release(sim, slot);
    }
    return started;
  }

  std::vector<RunEpisode> episodes_;
  std::string a_, b_;
  CountingScenes scenes_;
  std::vector<EpisodeStartError> errors;
};

const std::vector<size_t> kInterleaved = {0, 4, 1, 5, 2, 6, 3, 7};  // A0 B0 A1 B1 A2 B2 A3 B3

TEST_F(SlotSchedulerTest, LoadedScenesFirstLoadsEachSceneOnce) {
  auto sim = Sim(1);
  SlotScheduler scheduler(episodes_, kInterleaved, &scenes_, {}, 1);
  EXPECT_EQ(Run(scheduler, *sim), (std::vector<int64_t>{0, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_TRUE(errors.empty());
  EXPECT_EQ(scenes_.loads, (std::map<std::string, int>{{a_, 1}, {b_, 1}}));
  // A was released at the refill after its last episode; B stays until the next refill.
  EXPECT_EQ(scenes_.releases, (std::map<std::string, int>{{a_, 1}}));
  EXPECT_FALSE(scenes_.Loaded(a_));
  EXPECT_EQ(scheduler.started(), 8);
}

TEST_F(SlotSchedulerTest, ListOrderKeepsAScenesLoadedWhileEpisodesStillNeedIt) {
  auto sim = Sim(2);
  SlotSchedulerOptions o;
  o.prefer_loaded_scenes = false;
  SlotScheduler scheduler(episodes_, kInterleaved, &scenes_, o, 2);
  EXPECT_EQ(Run(scheduler, *sim), (std::vector<int64_t>{0, 4, 1, 5, 2, 6, 3, 7}));
  EXPECT_EQ(scenes_.loads, (std::map<std::string, int>{{a_, 1}, {b_, 1}}));
}

TEST_F(SlotSchedulerTest, EpisodesThatCannotStartAreReportedAndTheSlotTakesTheNext) {
  episodes_[1].error = "invalid episode";
  episodes_[2].spec.start.position.x += 1000.f;  // off the navmesh: the simulator's reset fails
  scenes_.refuse = b_;
  auto sim = Sim(1);
  SlotScheduler scheduler(episodes_, {0, 1, 2, 3, 4, 5, 6, 7}, &scenes_, {}, 1);
  EXPECT_EQ(Run(scheduler, *sim), (std::vector<int64_t>{0, 3}));
  ASSERT_EQ(errors.size(), 6u);
  EXPECT_EQ(errors[0].episode, 1u);
  EXPECT_EQ(errors[0].message, "invalid episode");
  EXPECT_FALSE(errors[0].scene_failed);
  EXPECT_EQ(errors[1].episode, 2u);
  EXPECT_NE(errors[1].message.find("navmesh"), std::string::npos) << errors[1].message;
  EXPECT_FALSE(errors[1].scene_failed);
  for (size_t i = 2; i < 6; ++i) {
    EXPECT_EQ(errors[i].episode, i + 2);
    EXPECT_TRUE(errors[i].scene_failed);
    EXPECT_EQ(errors[i].message, "refused " + b_);  // the source's message as it is (ScenePool names the path)
  }
}

TEST_F(SlotSchedulerTest, CyclingStartsOverAndFailsOnlyWhenAWholePassCannotStart) {
  auto sim = Sim(1);
  SlotSchedulerOptions o;
  o.cycle = true;
  o.list_name = "the test split";
  SlotScheduler scheduler(episodes_, {5, 6}, &scenes_, o, 1);
  EXPECT_EQ(Run(scheduler, *sim, 5), (std::vector<int64_t>{5, 6, 5, 6, 5}));
  EXPECT_EQ(scenes_.loads[b_], 1);  // a new pass keeps its scene

  episodes_[0].error = "bad 0";
  episodes_[1].error = "bad 1";
  SlotScheduler broken(episodes_, {0, 1}, &scenes_, o, 1);
  std::vector<EpisodeStartError> e;
  const Status s = broken.Refill(*sim, nullptr, nullptr, nullptr, &e);
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "none of the 2 episodes of the test split could start (first error: bad 0)");
  EXPECT_EQ(e.size(), 2u);
}

TEST_F(SlotSchedulerTest, RestartReplaysFromTheFirstEpisodeWithoutReloading) {
  auto sim = Sim(2);
  SlotScheduler scheduler(episodes_, {0, 1, 2}, &scenes_, {}, 2);
  std::vector<EpisodeStartError> e;
  ASSERT_TRUE(scheduler.Refill(*sim, nullptr, nullptr, nullptr, &e).ok());
  EXPECT_EQ(scheduler.episode(0), 0);
  EXPECT_EQ(scheduler.episode(1), 1);
  scheduler.Restart(*sim);
  EXPECT_FALSE(scheduler.AnyRunning());
  EXPECT_FALSE(sim->batch().active[0]);
  ASSERT_TRUE(scheduler.Refill(*sim, nullptr, nullptr, nullptr, &e).ok());
  EXPECT_EQ(scheduler.episode(0), 0);
  EXPECT_EQ(scheduler.episode(1), 1);
  EXPECT_EQ(scenes_.loads[a_], 1);
  EXPECT_TRUE(scenes_.releases.empty());
  EXPECT_TRUE(e.empty());
}

}  // namespace
}  // namespace bn
