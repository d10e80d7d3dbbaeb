#pragma once
// Furniture models of the house generator: real-world size ranges (house-generation.md section 2) and
// builders that assemble each piece from several parts (a chair has legs, seat and back; a bed a frame,
// mattress, pillows and headboard; ...). Internal to the generator.
#include <string>
#include <vector>

#include "src/core/rng.h"
#include "src/gen/house_config.h"
#include "src/gen/house_mesh_builder.h"

namespace bn::house {

enum class ModelKind {
  kFloor,    // stands on the floor (wall/corner/center/beside/front/around placement)
  kSurface,  // stands on top of another object (on placement)
  kWall,     // mounted on a wall (hang/window placement); never a floor obstacle
  kCeiling,  // hangs from the ceiling
};

struct ModelInfo {
  const char* name;      // model key used by the config
  const char* category;  // default semantic category
  ModelKind kind;
  RangeF width_m;  // along the wall it backs onto (local x)
  RangeF depth_m;  // away from the wall (local z)
  RangeF height_m;
  float clearance_m;  // default keep-free depth in front (or all round for center placement)
  bool surface;       // has a flat top other objects may stand on
};

const std::vector<ModelInfo>& Models();
const ModelInfo* FindModel(const std::string& name);

struct ModelSize {
  float w = 0, d = 0, h = 0;
};

// Draws a size inside the model's ranges; beds, sofas and tables scale with the room's floor area.
ModelSize SampleModelSize(const ModelInfo& model, CounterRng& rng, float room_area_m2);

// Appends the model's parts in the builder's frame (origin at the centre of the footprint on the support
// surface, front towards local +z). The footprint stays inside [-w/2, w/2] x [-d/2, d/2].
void BuildModel(const ModelInfo& model, const ModelSize& size, CounterRng& rng, MeshBuilder& builder);

// A colour with multiplicative per-channel jitter of up to +-amount.
Rgb Jitter(const Rgb& color, CounterRng& rng, float amount);

}  // namespace bn::house
