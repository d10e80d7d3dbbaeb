#pragma once
// The lockstep batch: N episode slots as a struct of arrays, advanced together by ordered stages
// (ARCHITECTURE §1). BatchSimulator owns the episode state, the renderer's observation buffers and the
// score stage; policies own their own per-slot state (src/sim/policy.h).
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "src/core/agent.h"
#include "src/core/status.h"
#include "src/nav/agent_dynamics.h"
#include "src/nav/greedy_follower.h"
#include "src/nav/navmesh.h"
#include "src/perception/detector.h"
#include "src/render/camera.h"
#include "src/sim/episode_spec.h"
#include "src/sim/metrics.h"

namespace bn {

class BatchRenderer;

struct SimConfig {
  CameraSpec camera;
  DynamicsConfig dynamics;
  int max_steps = 500;                  // actions per episode, STOP included (habitat max_episode_steps)
  float success_distance_m = 0.25f;     // the code's value; Habitat's ObjectNav default is 0.1
  float start_snap_max_m = 0.5f;        // a start farther than this (xz) from the navmesh is an error
  bool rgb = false;                     // render RGB as well (InstructNav's panorama)
  bool optimal_actions = true;          // run the greedy follower at reset for ASPL's a*
  float target_seen_fraction = 0.001f;  // a goal instance counts as seen at >= 0.1 % of the image
  // What the policies see (src/perception): none = the GT semantic frame; a validated model = its detected
  // frame (perception.detector: noisy). Metrics and target_seen always use the ground truth.
  std::optional<perception::DetectorModel> detector;
  uint64_t seed =
      0;  // sim.seed: keys the detector's draws (with episode, step, instance) and the policies' CounterRng streams
};

// What the policies know of a slot's objects: label -> category index into `names` (the scene's GT table,
// or the detector's [2n] table whose labels >= true_labels are false detections).
struct PerceivedObjects {
  const std::vector<int32_t>* category = nullptr;
  const std::vector<std::string>* names = nullptr;
  int32_t true_labels = 0;
};

// The sim.* and camera.* keys' ranges and rules (SimConfigKeys().Check), then target_seen_fraction. Errors name
// the key: "sim.max_steps = 0 is out of range: must be in [1, 1000000]".
Status ValidateSimConfig(const SimConfig& config);

template <class S>
class KeyTable;
// sim.* and camera.*
const KeyTable<SimConfig>& SimConfigKeys();

// Episode state, one entry per slot. Units in the comments; shapes are [N] unless noted.
struct EpisodeBatch {
  int num_slots = 0;
  std::vector<uint8_t> active;               // 1 while an episode occupies the slot (until it is released)
  std::vector<uint8_t> done;                 // 1 after STOP or the step limit
  std::vector<const SceneResources*> scene;  // the slot's scene (nullptr when idle)
  std::vector<const EpisodeSpec*> episode;   // the slot's episode (owned by the caller, outlives the slot)
  std::vector<Vec3f> position;               // [N][3] agent base, world frame, metres
  std::vector<float> yaw_rad;                // heading, yaw 0 faces -z, positive turns left
  std::vector<int32_t> steps;                // actions taken, STOP included
  std::vector<int32_t> last_action;          // the action applied at the last step (-1 after reset)
  std::vector<uint8_t> collided;             // the last move was blocked (habitat's collision rule)
  std::vector<uint8_t> stop_called;
  std::vector<float> path_length_m;                    // sum of Euclidean distances between consecutive positions
  std::vector<float> start_distance_m;                 // d0: geodesic start -> nearest view point, at reset
  std::vector<int32_t> closest_view_point;             // index into episode->view_points of that nearest view point
  std::vector<float> distance_to_goal_m;               // geodesic distance when the episode ended
  std::vector<int32_t> optimal_actions;                // greedy-follower actions to the goal incl. STOP, -1 unknown
  std::vector<int32_t> object_goal;                    // task category id
  std::vector<std::vector<uint8_t>> goal_object_mask;  // [N][max object id + 1] 1 for goal instances
  std::vector<uint8_t> target_seen;                    // a goal instance filled >= target_seen_fraction of an image
  std::vector<NavGoals> goals;                         // view points projected onto the navmesh once per episode
  std::vector<EpisodeMetrics> metrics;                 // filled when done

  void Resize(int n);
  AgentPose Pose(int slot) const { return {position[slot], yaw_rad[slot]}; }
};

class BatchSimulator {
 public:
  static Result<std::unique_ptr<BatchSimulator>> Create(const SimConfig& config, int num_slots);
  ~BatchSimulator();

  // Starts episodes in slots (in parallel): snaps the start onto the navmesh, computes d0 and a*, and
  // renders the first observation. Per-slot failures (start off the navmesh, no reachable view point) come
  // back as that slot's Status, the slot stays idle, and the others start.
  std::vector<Status> Reset(const std::vector<int>& slots, const std::vector<const EpisodeSpec*>& episodes,
                            const std::vector<const SceneResources*>& scenes);
  // Frees a slot after its episode was read out.
  void Release(int slot);

  // The simulator's stages of a step (StepBatch in src/sim/step.h runs them in order with the policy's).
  // Each runs over every running slot (active and not done).
  // actions[N]; ignored for slots not running and for slots `frozen(slot)` says wait (e.g. for an LLM).
  void Move(const Action* actions, const std::function<bool(int)>& frozen = nullptr);
  // Renders the slots that moved this step. With config.rgb, rgb_wanted(slot) == false skips the colour
  // shading of that slot's frame (its rgb() then holds an older frame); empty: every slot gets RGB.
  void Sense(const std::function<bool(int)>& rgb_wanted = {});
  // The detect stage (after sense, before the policies map): the detector model's frame for the slots with
  // frames[s] != 0. Nothing to do under the GT detector.
  void Detect(const std::vector<uint8_t>& frames);
  void Score();  // target visibility; metrics and done flags of finished slots

  const SimConfig& config() const { return config_; }
  const EpisodeBatch& batch() const { return batch_; }
  int num_slots() const { return batch_.num_slots; }
  bool Running(int slot) const { return batch_.active[slot] && !batch_.done[slot]; }
  // Slots that finished during the last Score (their metrics are final).
  const std::vector<int>& finished() const { return finished_; }
  // [N] 1 for the slots that got a frame in the last Sense on which their episode goes on (the action was not
  // STOP and steps < max_steps): the frames the observe stage (map, plan) works on. The frame after an
  // episode's last action is rendered (for the target-seen check) but not observed, as in the seed.
  const std::vector<uint8_t>& new_frames() const { return new_frames_; }
  const BatchRenderer& renderer() const { return *renderer_; }
  const float* depth(int slot) const;       // [H][W] metres, 0 invalid
  const int32_t* semantic(int slot) const;  // [H][W] object id, -1 none (ground truth)
  // What the policies see: the detected labels of the last Detect (see PerceivedObjects), or the GT ids.
  bool detector_enabled() const { return config_.detector.has_value(); }
  const int32_t* perceived_ids(int slot) const;
  PerceivedObjects perceived_objects(int slot) const;
  const uint8_t* rgb(int slot) const;  // [H][W][3] or nullptr
  CameraIntrinsics intrinsics() const;
  EpisodeOutcome Outcome(int slot) const;

 private:
  BatchSimulator() = default;
  Status ResetOne(int slot, const EpisodeSpec& episode, const SceneResources& scene);
  void RenderSlots(const std::vector<uint8_t>& mask, const uint8_t* rgb_wanted = nullptr);
  void CheckTargetSeen(int slot);  // goal pixels in the slot's current semantic image

  SimConfig config_;
  GreedyFollowerConfig follower_config_;
  EpisodeBatch batch_;
  std::unique_ptr<BatchRenderer> renderer_;
  std::vector<AgentPose> poses_;            // scratch: poses for the renderer
  std::vector<const RenderScene*> scenes_;  // scratch: scenes for the renderer
  std::vector<uint8_t> render_mask_;        // scratch: slots to render
  std::vector<uint8_t> rgb_mask_;           // scratch: rendered slots that also want RGB
  std::vector<uint8_t> just_finished_;      // scratch: slots the current Score finished
  std::vector<uint8_t> new_frames_;
  std::vector<int> finished_;
  // The detector (config_.detector): per slot its episode state and the detected frame [N][H][W]; scratch per
  // worker thread.
  std::vector<perception::DetectorEpisode> detector_episode_;
  std::vector<int32_t> detected_;
  std::vector<std::unique_ptr<perception::DetectorScratch>> detector_scratch_;
};

}  // namespace bn
