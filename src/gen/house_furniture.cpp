#include "src/gen/house_furniture.h"

#include <algorithm>
#include <cmath>

namespace bn::house {
namespace {

// Sizes: typical retail dimensions (house-generation.md section 2), width x depth x height in metres.
const std::vector<ModelInfo> kModels = {
    // name, category, kind, width, depth, height, clearance, surface
    {"chair", "chair", ModelKind::kFloor, {0.44f, 0.52f}, {0.46f, 0.54f}, {0.82f, 0.95f}, 0.45f, false},
    {"armchair", "chair", ModelKind::kFloor, {0.78f, 0.95f}, {0.78f, 0.90f}, {0.80f, 0.95f}, 0.50f, false},
    {"sofa", "sofa", ModelKind::kFloor, {1.45f, 2.30f}, {0.85f, 0.97f}, {0.80f, 0.90f}, 0.55f, false},
    {"bed", "bed", ModelKind::kFloor, {1.02f, 2.03f}, {2.05f, 2.20f}, {0.95f, 1.20f}, 0.55f, false},
    {"toilet", "toilet", ModelKind::kFloor, {0.40f, 0.46f}, {0.64f, 0.75f}, {0.74f, 0.80f}, 0.55f, false},
    {"tv_monitor", "tv_monitor", ModelKind::kSurface, {0.80f, 1.45f}, {0.22f, 0.28f}, {0.55f, 0.95f}, 0.0f, false},
    {"wall_tv", "tv_monitor", ModelKind::kWall, {1.00f, 1.45f}, {0.05f, 0.06f}, {0.56f, 0.82f}, 0.0f, false},
    {"plant", "plant", ModelKind::kFloor, {0.34f, 0.55f}, {0.34f, 0.55f}, {0.60f, 1.60f}, 0.30f, false},
    {"small_plant", "plant", ModelKind::kSurface, {0.14f, 0.24f}, {0.14f, 0.24f}, {0.22f, 0.45f}, 0.0f, false},
    {"table", "table", ModelKind::kFloor, {1.20f, 1.80f}, {0.85f, 1.00f}, {0.74f, 0.76f}, 1.00f, true},
    {"coffee_table", "table", ModelKind::kFloor, {0.90f, 1.20f}, {0.50f, 0.70f}, {0.40f, 0.48f}, 0.40f, true},
    {"side_table", "table", ModelKind::kFloor, {0.45f, 0.60f}, {0.40f, 0.55f}, {0.50f, 0.65f}, 0.35f, true},
    {"cabinet", "cabinet", ModelKind::kFloor, {0.80f, 1.60f}, {0.40f, 0.50f}, {0.70f, 0.90f}, 0.50f, true},
    {"tv_stand", "cabinet", ModelKind::kFloor, {1.20f, 1.80f}, {0.40f, 0.50f}, {0.45f, 0.60f}, 0.50f, true},
    {"sink", "sink", ModelKind::kFloor, {0.60f, 1.00f}, {0.50f, 0.58f}, {0.80f, 0.90f}, 0.55f, false},
    {"kitchen_sink", "sink", ModelKind::kSurface, {0.55f, 0.80f}, {0.40f, 0.46f}, {0.25f, 0.32f}, 0.0f, false},
    {"bathtub", "bathtub", ModelKind::kFloor, {1.50f, 1.70f}, {0.70f, 0.80f}, {0.45f, 0.58f}, 0.50f, false},
    {"shower", "shower", ModelKind::kFloor, {0.80f, 0.95f}, {0.80f, 0.95f}, {1.95f, 2.05f}, 0.50f, false},
    {"counter", "counter", ModelKind::kFloor, {1.20f, 2.60f}, {0.60f, 0.64f}, {0.90f, 0.92f}, 0.80f, true},
    {"refrigerator", "refrigerator", ModelKind::kFloor, {0.70f, 0.90f}, {0.70f, 0.80f}, {1.70f, 1.85f}, 0.80f, false},
    {"oven", "oven", ModelKind::kFloor, {0.60f, 0.76f}, {0.60f, 0.65f}, {0.90f, 0.92f}, 0.80f, false},
    {"desk", "desk", ModelKind::kFloor, {1.10f, 1.50f}, {0.60f, 0.75f}, {0.73f, 0.76f}, 0.70f, true},
    {"bookshelf", "bookshelf", ModelKind::kFloor, {0.80f, 1.20f}, {0.30f, 0.38f}, {1.80f, 2.00f}, 0.50f, false},
    {"wardrobe", "wardrobe", ModelKind::kFloor, {1.00f, 2.00f}, {0.55f, 0.62f}, {1.90f, 2.20f}, 0.60f, false},
    {"washing_machine",
     "washing_machine",
     ModelKind::kFloor,
     {0.60f, 0.69f},
     {0.60f, 0.68f},
     {0.85f, 0.95f},
     0.60f,
     false},
    {"nightstand", "nightstand", ModelKind::kFloor, {0.40f, 0.55f}, {0.35f, 0.45f}, {0.50f, 0.65f}, 0.0f, true},
    {"chest_of_drawers",
     "chest_of_drawers",
     ModelKind::kFloor,
     {0.80f, 1.40f},
     {0.45f, 0.50f},
     {0.80f, 1.00f},
     0.50f,
     true},
    {"stool", "stool", ModelKind::kFloor, {0.34f, 0.40f}, {0.34f, 0.40f}, {0.45f, 0.75f}, 0.30f, false},
    {"floor_lamp", "lamp", ModelKind::kFloor, {0.30f, 0.40f}, {0.30f, 0.40f}, {1.50f, 1.80f}, 0.0f, false},
    {"ceiling_lamp", "lamp", ModelKind::kCeiling, {0.30f, 0.50f}, {0.30f, 0.50f}, {0.30f, 0.60f}, 0.0f, false},
    {"trash_can", "trash_can", ModelKind::kFloor, {0.25f, 0.35f}, {0.25f, 0.35f}, {0.35f, 0.60f}, 0.0f, false},
    {"microwave", "microwave", ModelKind::kSurface, {0.45f, 0.55f}, {0.34f, 0.40f}, {0.27f, 0.32f}, 0.0f, false},
    {"picture", "picture", ModelKind::kWall, {0.40f, 1.20f}, {0.03f, 0.03f}, {0.30f, 0.90f}, 0.0f, false},
    {"mirror", "mirror", ModelKind::kWall, {0.50f, 0.90f}, {0.02f, 0.02f}, {0.60f, 0.90f}, 0.0f, false},
    {"window", "window", ModelKind::kWall, {0.80f, 1.60f}, {0.04f, 0.04f}, {1.00f, 1.30f}, 0.0f, false},
    {"door", "door", ModelKind::kWall, {0.90f, 1.00f}, {0.04f, 0.04f}, {2.03f, 2.10f}, 0.0f, false},
};

const Rgb kWoods[] = {{150, 111, 51}, {120, 81, 45}, {193, 154, 107}, {222, 184, 135}, {92, 64, 51}, {236, 226, 206}};
const Rgb kFabrics[] = {{110, 120, 135}, {150, 62, 60},   {72, 92, 72},   {182, 172, 150},
                        {62, 62, 72},    {204, 194, 172}, {88, 108, 150}, {140, 110, 90}};
const Rgb kBedding[] = {{236, 236, 230}, {200, 214, 230}, {222, 206, 190}, {170, 190, 170}, {214, 180, 180}};
const Rgb kGreens[] = {{60, 120, 50}, {42, 100, 44}, {86, 140, 62}, {50, 110, 80}};
const Rgb kPots[] = {{176, 92, 62}, {230, 230, 226}, {60, 60, 64}, {150, 140, 120}};
const Rgb kBooks[] = {{160, 40, 40}, {40, 70, 140},   {40, 110, 60}, {220, 200, 120},
                      {90, 50, 100}, {230, 230, 220}, {30, 30, 30},  {200, 110, 40}};
const Rgb kPorcelain{242, 242, 238};
const Rgb kSteel{186, 188, 192};
const Rgb kDark{38, 38, 42};
const Rgb kScreen{22, 26, 34};
const Rgb kGlass{196, 222, 230};

template <size_t N>
Rgb Pick(const Rgb (&palette)[N], CounterRng& rng) {
  return palette[rng.UniformInt(static_cast<uint32_t>(N))];
}

float U(CounterRng& rng, float lo, float hi) { return static_cast<float>(rng.Uniform(lo, hi)); }

Rgb Shade(const Rgb& c, float f) {
  auto ch = [f](uint8_t v) { return static_cast<uint8_t>(std::clamp(std::lround(v * f), 0l, 255l)); };
  return {ch(c[0]), ch(c[1]), ch(c[2])};
}

using B = MeshBuilder;

// Four legs of side `leg` at the corners of [-w/2, w/2] x [-d/2, d/2], inset by `inset`, height y0..y1.
void Legs(B& b, float w, float d, float leg, float inset, float y0, float y1, const Rgb& c) {
  for (int sx = -1; sx <= 1; sx += 2) {
    for (int sz = -1; sz <= 1; sz += 2) {
      const float cx = sx * (w / 2 - inset - leg / 2), cz = sz * (d / 2 - inset - leg / 2);
      b.Box({cx - leg / 2, y0, cz - leg / 2}, {cx + leg / 2, y1, cz + leg / 2}, c, B::kNegY);
    }
  }
}

// A row of door or drawer fronts on the +z face of a body [-w/2, w/2] x [y0, y1] at z = zf.
void Fronts(B& b, float w, float y0, float y1, float zf, int columns, int rows, const Rgb& c, const Rgb& handle) {
  const float gap = 0.008f;
  const float cw = w / columns, rh = (y1 - y0) / rows;
  for (int i = 0; i < columns; ++i) {
    for (int j = 0; j < rows; ++j) {
      const float x0 = -w / 2 + i * cw + gap, x1 = -w / 2 + (i + 1) * cw - gap;
      const float fy0 = y0 + j * rh + gap, fy1 = y0 + (j + 1) * rh - gap;
      b.Box({x0, fy0, zf}, {x1, fy1, zf + 0.008f}, c, B::kNegZ);
      // Handle: centred on drawers, near the meeting edge on doors.
      const float hx = rows > 1 ? (x0 + x1) / 2 : (i % 2 == 0 ? x1 - 0.05f : x0 + 0.05f);
      const float hy = rows > 1 ? (fy0 + fy1) / 2 : fy1 - std::min(0.12f, (fy1 - fy0) * 0.3f);
      const float hw = rows > 1 ? 0.05f : 0.008f, hh = rows > 1 ? 0.008f : 0.05f;
      b.Box({hx - hw, hy - hh, zf + 0.008f}, {hx + hw, hy + hh, zf + 0.016f}, handle, B::kNegZ);
    }
  }
}

void BuildChair(const ModelSize& s, CounterRng& rng, B& b) {
  const Rgb wood = Jitter(Pick(kWoods, rng), rng, 0.08f);
  const Rgb seat = rng.Uniform() < 0.5 ? wood : Jitter(Pick(kFabrics, rng), rng, 0.08f);
  const float seat_h = std::min(0.46f, s.h * 0.52f), leg = 0.035f, th = 0.04f;
  Legs(b, s.w, s.d, leg, 0.01f, 0, seat_h - th, Shade(wood, 0.85f));
  b.Box({-s.w / 2, seat_h - th, -s.d / 2}, {s.w / 2, seat_h, s.d / 2}, seat);
  const float z0 = -s.d / 2 + 0.01f, z1 = z0 + leg;
  for (int sx = -1; sx <= 1; sx += 2) {  // back posts continue the rear legs
    const float cx = sx * (s.w / 2 - 0.01f - leg / 2);
    b.Box({cx - leg / 2, seat_h, z0}, {cx + leg / 2, s.h, z1}, Shade(wood, 0.85f), B::kNegY);
  }
  b.Box({-s.w / 2 + 0.01f, seat_h + 0.16f, z0}, {s.w / 2 - 0.01f, s.h - 0.02f, z1 + 0.01f}, seat);
}

void BuildArmchair(const ModelSize& s, CounterRng& rng, B& b) {
  const Rgb fabric = Jitter(Pick(kFabrics, rng), rng, 0.08f);
  const Rgb feet = Shade(Pick(kWoods, rng), 0.7f);
  const float arm = 0.14f, back = 0.18f, base_y = 0.08f, seat_y = 0.42f;
  Legs(b, s.w, s.d, 0.05f, 0.03f, 0, base_y, feet);
  b.Box({-s.w / 2 + arm, base_y, -s.d / 2 + back}, {s.w / 2 - arm, seat_y - 0.08f, s.d / 2}, Shade(fabric, 0.9f));
  b.Box({-s.w / 2 + arm, seat_y - 0.08f, -s.d / 2 + back}, {s.w / 2 - arm, seat_y, s.d / 2 - 0.01f}, fabric);
  b.Box({-s.w / 2, base_y, -s.d / 2}, {s.w / 2, s.h, -s.d / 2 + back}, Shade(fabric, 0.95f));
  for (int sx = -1; sx <= 1; sx += 2) {
    const float x0 = sx < 0 ? -s.w / 2 : s.w / 2 - arm;
    b.Box({x0, base_y, -s.d / 2 + back}, {x0 + arm, 0.62f, s.d / 2}, Shade(fabric, 0.92f));
  }
}

void BuildSofa(const ModelSize& s, CounterRng& rng, B& b) {
  const Rgb fabric = Jitter(Pick(kFabrics, rng), rng, 0.08f);
  const Rgb feet = Shade(Pick(kWoods, rng), 0.7f);
  const float arm = 0.18f, back = 0.2f, base_y = 0.08f, seat_y = 0.44f;
  Legs(b, s.w, s.d, 0.05f, 0.04f, 0, base_y, feet);
  b.Box({-s.w / 2, base_y, -s.d / 2}, {s.w / 2, seat_y - 0.1f, s.d / 2}, Shade(fabric, 0.88f));
  b.Box({-s.w / 2, base_y, -s.d / 2}, {s.w / 2, s.h, -s.d / 2 + back}, Shade(fabric, 0.95f));
  for (int sx = -1; sx <= 1; sx += 2) {
    const float x0 = sx < 0 ? -s.w / 2 : s.w / 2 - arm;
    b.Box({x0, seat_y - 0.1f, -s.d / 2 + back}, {x0 + arm, 0.64f, s.d / 2}, Shade(fabric, 0.92f));
  }
  const int seats = s.w > 1.75f ? 3 : 2;
  const float inner = s.w - 2 * arm, cw = inner / seats;
  for (int i = 0; i < seats; ++i) {
    const float x0 = -s.w / 2 + arm + i * cw;
    b.Box({x0 + 0.005f, seat_y - 0.1f, -s.d / 2 + back}, {x0 + cw - 0.005f, seat_y, s.d / 2 - 0.01f}, fabric);
    b.Box({x0 + 0.01f, seat_y, -s.d / 2 + back}, {x0 + cw - 0.01f, s.h - 0.06f, -s.d / 2 + back + 0.14f},
          Shade(fabric, 1.05f));
  }
}

void BuildBed(const ModelSize& s, CounterRng& rng, B& b) {
  const Rgb wood = Jitter(Pick(kWoods, rng), rng, 0.08f);
  const Rgb sheet = Jitter(Pick(kBedding, rng), rng, 0.04f);
  const Rgb blanket = Jitter(Pick(kFabrics, rng), rng, 0.1f);
  const float head = 0.07f, frame_y0 = 0.1f, frame_y1 = 0.34f, mat_y1 = 0.58f;
  Legs(b, s.w, s.d, 0.06f, 0.02f, 0, frame_y0, Shade(wood, 0.8f));
  b.Box({-s.w / 2, frame_y0, -s.d / 2 + head}, {s.w / 2, frame_y1, s.d / 2}, wood);
  b.Box({-s.w / 2, 0, -s.d / 2}, {s.w / 2, s.h, -s.d / 2 + head}, Shade(wood, 0.9f), B::kNegY);
  const float mx = s.w / 2 - 0.03f;
  b.Box({-mx, frame_y1, -s.d / 2 + head + 0.02f}, {mx, mat_y1, s.d / 2 - 0.03f}, sheet);
  b.Box({-mx - 0.005f, mat_y1 - 0.12f, -s.d / 2 + head + 0.55f}, {mx + 0.005f, mat_y1 + 0.03f, s.d / 2 - 0.025f},
        blanket, B::kNegY);
  const int pillows = s.w > 1.3f ? 2 : 1;
  const float pw = (2 * mx - 0.1f) / pillows;
  for (int i = 0; i < pillows; ++i) {
    const float x0 = -mx + 0.05f + i * pw;
    b.Box({x0 + 0.02f, mat_y1, -s.d / 2 + head + 0.06f}, {x0 + pw - 0.02f, mat_y1 + 0.12f, -s.d / 2 + head + 0.44f},
          Shade(sheet, 1.03f), B::kNegY);
  }
}

void BuildToilet(const ModelSize& s, CounterRng& rng, B& b) {
  const Rgb white = Jitter(kPorcelain, rng, 0.02f);
  const float tank_d = 0.2f, rz = (s.d - tank_d) / 2, rx = s.w * 0.45f;
  const float cz = -s.d / 2 + tank_d + rz - 0.02f;
  b.Box({-s.w / 2, 0.40f, -s.d / 2}, {s.w / 2, s.h, -s.d / 2 + tank_d}, white);
  b.Box({-0.04f, s.h, -s.d / 2 + 0.07f}, {0.04f, s.h + 0.005f, -s.d / 2 + 0.13f}, kSteel, B::kNegY);  // flush button
  b.Cylinder({0, 0, cz}, Axis::kY, 0.2f, rx * 0.6f, rz * 0.6f, 12, white);                            // pedestal
  b.Cylinder({0, 0.2f, cz}, Axis::kY, 0.19f, rx, rz, 14, white);                                      // bowl
  const Rgb seat = rng.Uniform() < 0.7 ? Shade(white, 0.97f) : Jitter(Pick(kWoods, rng), rng, 0.05f);
  b.Cylinder({0, 0.39f, cz}, Axis::kY, 0.03f, rx, rz, 14, seat);                        // seat and lid
  b.Box({-rx * 0.5f, 0.2f, -s.d / 2 + tank_d - 0.03f}, {rx * 0.5f, 0.40f, cz}, white);  // neck to the tank
}

void BuildTv(const ModelSize& s, CounterRng& rng, B& b, bool stand) {
  const Rgb bezel = Jitter(kDark, rng, 0.1f);
  const float screen_h = s.w * 0.5625f;
  float y0 = 0;
  if (stand) {
    b.Box({-0.2f * s.w, 0, -0.1f}, {0.2f * s.w, 0.02f, 0.1f}, bezel, B::kNegY);
    b.Box({-0.03f, 0.02f, -0.025f}, {0.03f, 0.12f, 0.015f}, bezel);
    y0 = s.h - screen_h;
  }
  const float z0 = stand ? -0.03f : -s.d / 2, z1 = stand ? 0.02f : s.d / 2 - 0.002f;
  b.Box({-s.w / 2, y0, z0}, {s.w / 2, y0 + screen_h, z1}, bezel);
  b.Quad({-s.w / 2 + 0.015f, y0 + 0.015f, z1 + 0.001f}, {s.w / 2 - 0.015f, y0 + 0.015f, z1 + 0.001f},
         {s.w / 2 - 0.015f, y0 + screen_h - 0.015f, z1 + 0.001f},
         {-s.w / 2 + 0.015f, y0 + screen_h - 0.015f, z1 + 0.001f}, {0, 0, 1}, Jitter(kScreen, rng, 0.2f));
}

void BuildPlant(const ModelSize& s, CounterRng& rng, B& b) {
  const Rgb pot = Jitter(Pick(kPots, rng), rng, 0.06f);
  const float r = std::min(s.w, s.d) / 2;
  const float pot_r = r * 0.75f, pot_h = std::clamp(s.h * 0.3f, 0.08f, 0.45f);
  b.Cone({0, 0, 0}, pot_h, pot_r * 0.8f, pot_r, 10, pot);
  b.Cylinder({0, pot_h - 0.02f, 0}, Axis::kY, 0.021f, pot_r * 0.92f, pot_r * 0.92f, 10, {74, 52, 36});  // soil
  const float stem_top = pot_h + (s.h - pot_h) * 0.35f;
  b.Cylinder({0, pot_h, 0}, Axis::kY, stem_top - pot_h, r * 0.06f, r * 0.06f, 6, {96, 74, 48});
  const int blobs = 2 + static_cast<int>(rng.UniformInt(3));
  const float fol_h = s.h - pot_h;
  for (int i = 0; i < blobs; ++i) {
    const float ry = fol_h * U(rng, 0.25f, 0.4f);
    const float cy = std::clamp(pot_h + fol_h * U(rng, 0.35f, 0.7f), pot_h + ry, s.h - ry);
    const float rr = r * U(rng, 0.6f, 0.95f);
    const float ox = U(rng, -1, 1) * (r - rr), oz = U(rng, -1, 1) * (r - rr);
    b.Ellipsoid({ox, cy, oz}, {rr, ry, rr}, 8, 5, Jitter(Pick(kGreens, rng), rng, 0.12f));
  }
}

void BuildTable(const ModelSize& s, CounterRng& rng, B& b, bool shelf) {
  const Rgb wood = Jitter(Pick(kWoods, rng), rng, 0.08f);
  const float top = 0.04f, leg = s.w > 1 ? 0.06f : 0.045f;
  Legs(b, s.w, s.d, leg, 0.04f, 0, s.h - top, Shade(wood, 0.85f));
  b.Box({-s.w / 2, s.h - top, -s.d / 2}, {s.w / 2, s.h, s.d / 2}, wood);
  if (shelf)
    b.Box({-s.w / 2 + 0.06f, 0.1f, -s.d / 2 + 0.06f}, {s.w / 2 - 0.06f, 0.12f, s.d / 2 - 0.06f}, Shade(wood, 0.9f));
}

// Cabinet-like body with fronts: cabinets, tv stands, nightstands, dressers, wardrobes, counters.
void BuildCabinetBody(const ModelSize& s, CounterRng& rng, B& b, int columns, int rows, bool open_shelf,
                      const Rgb& body, const Rgb* top_color) {
  const Rgb front = Shade(body, 1.06f), handle = Jitter(kSteel, rng, 0.05f);
  const float plinth = 0.06f, top = top_color ? 0.04f : 0.0f, zf = s.d / 2 - 0.016f;
  b.Box({-s.w / 2 + 0.01f, 0, -s.d / 2}, {s.w / 2 - 0.01f, plinth, zf - 0.04f}, Shade(body, 0.6f), B::kNegY);
  b.Box({-s.w / 2, plinth, -s.d / 2}, {s.w / 2, s.h - top, zf}, body, B::kNegY);
  if (top_color) b.Box({-s.w / 2, s.h - top, -s.d / 2}, {s.w / 2, s.h, s.d / 2}, *top_color);
  const float fy1 = s.h - top - 0.01f;
  if (open_shelf) {
    const float mid = plinth + (fy1 - plinth) * 0.5f;
    Fronts(b, s.w, plinth + 0.01f, mid, zf, columns, 1, front, handle);
    b.Box({-s.w / 2 + 0.03f, mid + 0.02f, zf - 0.3f * s.d}, {s.w / 2 - 0.03f, fy1 - 0.02f, zf + 0.001f}, kDark, 0);
  } else {
    Fronts(b, s.w, plinth + 0.01f, fy1, zf, columns, rows, front, handle);
  }
}

void BuildSinkVanity(const ModelSize& s, CounterRng& rng, B& b) {
  const Rgb body = rng.Uniform() < 0.5 ? Jitter(Pick(kWoods, rng), rng, 0.06f) : Jitter(kPorcelain, rng, 0.03f);
  const Rgb white = Jitter(kPorcelain, rng, 0.02f);
  ModelSize base = s;
  base.h = s.h - 0.15f;
  const Rgb top = Shade(white, 0.96f);
  BuildCabinetBody(base, rng, b, s.w > 0.8f ? 2 : 1, 1, false, body, &top);
  const float bw = std::min(0.5f, s.w - 0.1f) / 2, bz = 0.02f;
  b.Box({-bw, base.h, -0.18f + bz}, {bw, base.h + 0.12f, 0.18f + bz}, white, B::kNegY);  // basin
  b.Quad({-bw + 0.03f, base.h + 0.121f, -0.15f + bz}, {bw - 0.03f, base.h + 0.121f, -0.15f + bz},
         {bw - 0.03f, base.h + 0.121f, 0.15f + bz}, {-bw + 0.03f, base.h + 0.121f, 0.15f + bz}, {0, 1, 0},
         Shade(white, 0.82f));
  b.Cylinder({0, base.h, -s.d / 2 + 0.06f}, Axis::kY, 0.15f, 0.015f, 0.015f, 8, kSteel);  // faucet
  b.Box({-0.012f, base.h + 0.13f, -s.d / 2 + 0.06f}, {0.012f, base.h + 0.15f, -s.d / 2 + 0.16f}, kSteel);
}

void BuildKitchenSink(const ModelSize& s, CounterRng& rng, B& b) {
  const Rgb steel = Jitter(kSteel, rng, 0.04f);
  b.Box({-s.w / 2, 0, -s.d / 2 + 0.08f}, {s.w / 2, 0.012f, s.d / 2}, steel, B::kNegY);
  b.Quad({-s.w / 2 + 0.04f, 0.013f, -s.d / 2 + 0.12f}, {s.w / 2 - 0.04f, 0.013f, -s.d / 2 + 0.12f},
         {s.w / 2 - 0.04f, 0.013f, s.d / 2 - 0.04f}, {-s.w / 2 + 0.04f, 0.013f, s.d / 2 - 0.04f}, {0, 1, 0},
         Shade(steel, 0.55f));
  b.Cylinder({0, 0, -s.d / 2 + 0.04f}, Axis::kY, s.h, 0.018f, 0.018f, 8, steel);
  b.Box({-0.014f, s.h - 0.03f, -s.d / 2 + 0.04f}, {0.014f, s.h, -s.d / 2 + 0.22f}, steel);
}

void BuildBathtub(const ModelSize& s, CounterRng& rng, B& b) {
  const Rgb white = Jitter(kPorcelain, rng, 0.02f);
  const float rim = 0.08f;
  b.Box({-s.w / 2, 0, -s.d / 2}, {s.w / 2, 0.12f, s.d / 2}, Shade(white, 0.96f), B::kNegY);
  b.Box({-s.w / 2, 0.12f, -s.d / 2}, {s.w / 2, s.h, -s.d / 2 + rim}, white);
  b.Box({-s.w / 2, 0.12f, s.d / 2 - rim}, {s.w / 2, s.h, s.d / 2}, white);
  b.Box({-s.w / 2, 0.12f, -s.d / 2 + rim}, {-s.w / 2 + rim, s.h, s.d / 2 - rim}, white);
  b.Box({s.w / 2 - rim, 0.12f, -s.d / 2 + rim}, {s.w / 2, s.h, s.d / 2 - rim}, white);
  b.Cylinder({-s.w / 2 + 0.04f, s.h, 0}, Axis::kY, 0.12f, 0.015f, 0.015f, 8, kSteel);
}

void BuildShower(const ModelSize& s, CounterRng& rng, B& b) {
  const Rgb tray = Jitter(kPorcelain, rng, 0.02f), glass = Jitter(kGlass, rng, 0.03f);
  const float g = 0.01f;
  b.Box({-s.w / 2, 0, -s.d / 2}, {s.w / 2, 0.08f, s.d / 2}, tray, B::kNegY);
  b.Box({-s.w / 2, 0.08f, s.d / 2 - g}, {s.w * 0.1f, s.h, s.d / 2}, glass);     // front panel
  b.Box({-s.w / 2, 0.08f, -s.d / 2}, {-s.w / 2 + g, s.h, s.d / 2 - g}, glass);  // side panels
  b.Box({s.w / 2 - g, 0.08f, -s.d / 2}, {s.w / 2, s.h, s.d / 2 - g}, glass);
  b.Box({-0.015f, s.h - 0.15f, -s.d / 2}, {0.015f, s.h - 0.12f, -s.d / 2 + 0.25f}, kSteel);   // arm
  b.Cylinder({0, s.h - 0.17f, -s.d / 2 + 0.25f}, Axis::kY, 0.03f, 0.08f, 0.08f, 10, kSteel);  // head
}

void BuildCounter(const ModelSize& s, CounterRng& rng, B& b) {
  const Rgb body = rng.Uniform() < 0.5 ? Jitter(Pick(kWoods, rng), rng, 0.06f) : Jitter({232, 230, 222}, rng, 0.03f);
  const Rgb tops[] = {{60, 60, 62}, {220, 216, 206}, {150, 140, 130}, {40, 44, 50}};
  const Rgb top = Jitter(Pick(tops, rng), rng, 0.05f);
  const int doors = std::max(1, static_cast<int>(std::lround(s.w / 0.5f)));
  BuildCabinetBody(s, rng, b, doors, 1, false, body, &top);
}

void BuildRefrigerator(const ModelSize& s, CounterRng& rng, B& b) {
  const Rgb shell = rng.Uniform() < 0.6 ? Jitter(kSteel, rng, 0.04f) : Jitter({236, 236, 234}, rng, 0.02f);
  const float zf = s.d / 2 - 0.03f, split = s.h * 0.62f;
  b.Box({-s.w / 2, 0, -s.d / 2}, {s.w / 2, s.h, zf}, Shade(shell, 0.9f), B::kNegY);
  b.Box({-s.w / 2, 0.02f, zf}, {s.w / 2, split - 0.006f, zf + 0.02f}, shell, B::kNegZ);
  b.Box({-s.w / 2, split + 0.006f, zf}, {s.w / 2, s.h - 0.01f, zf + 0.02f}, shell, B::kNegZ);
  const Rgb handle = Shade(shell, 0.7f);
  b.Box({s.w / 2 - 0.07f, split - 0.45f, zf + 0.02f}, {s.w / 2 - 0.05f, split - 0.1f, zf + 0.03f}, handle, B::kNegZ);
  b.Box({s.w / 2 - 0.07f, split + 0.08f, zf + 0.02f}, {s.w / 2 - 0.05f, split + 0.4f, zf + 0.03f}, handle, B::kNegZ);
}

void BuildOven(const ModelSize& s, CounterRng& rng, B& b) {
  const Rgb steel = Jitter(kSteel, rng, 0.04f);
  const float zf = s.d / 2 - 0.02f;
  b.Box({-s.w / 2, 0, -s.d / 2}, {s.w / 2, s.h - 0.03f, zf}, steel, B::kNegY);
  b.Box({-s.w / 2, s.h - 0.03f, -s.d / 2}, {s.w / 2, s.h, s.d / 2}, kDark);  // cooktop
  for (int i = 0; i < 4; ++i) {
    const float cx = (i % 2 == 0 ? -1 : 1) * s.w * 0.22f, cz = (i < 2 ? -1 : 1) * s.d * 0.2f;
    b.Cylinder({cx, s.h, cz}, Axis::kY, 0.008f, 0.09f, 0.09f, 10, Shade(kDark, 0.6f));
  }
  b.Box({-s.w / 2 + 0.04f, 0.12f, zf}, {s.w / 2 - 0.04f, s.h - 0.16f, zf + 0.02f}, Shade(steel, 0.95f), B::kNegZ);
  b.Quad({-s.w / 2 + 0.1f, 0.22f, zf + 0.021f}, {s.w / 2 - 0.1f, 0.22f, zf + 0.021f},
         {s.w / 2 - 0.1f, s.h - 0.26f, zf + 0.021f}, {-s.w / 2 + 0.1f, s.h - 0.26f, zf + 0.021f}, {0, 0, 1}, kScreen);
  b.Box({-s.w / 2 + 0.08f, s.h - 0.2f, zf + 0.02f}, {s.w / 2 - 0.08f, s.h - 0.18f, zf + 0.035f}, Shade(steel, 0.7f),
        B::kNegZ);  // handle bar
}

void BuildDesk(const ModelSize& s, CounterRng& rng, B& b) {
  const Rgb wood = Jitter(Pick(kWoods, rng), rng, 0.08f);
  const float top = 0.035f, side = 0.03f;
  b.Box({-s.w / 2, s.h - top, -s.d / 2}, {s.w / 2, s.h, s.d / 2}, wood);
  b.Box({-s.w / 2, 0, -s.d / 2}, {-s.w / 2 + side, s.h - top, s.d / 2}, Shade(wood, 0.9f), B::kNegY);
  const float dw = std::min(0.42f, s.w * 0.35f);
  ModelSize drawers{dw, s.d - 0.04f, s.h - top};
  b.Box({-s.w / 2 + side, 0.4f, -s.d / 2 + 0.02f}, {s.w / 2 - dw, 0.42f, s.d / 2 - 0.1f}, Shade(wood, 0.9f));
  Frame f = b.frame();
  Frame sub = f;
  sub.origin = f.ToWorld({s.w / 2 - dw / 2, 0, -0.02f});
  b.SetFrame(sub);
  BuildCabinetBody(drawers, rng, b, 1, 3, false, Shade(wood, 0.95f), nullptr);
  b.SetFrame(f);
}

void BuildBookshelf(const ModelSize& s, CounterRng& rng, B& b) {
  const Rgb wood = Jitter(Pick(kWoods, rng), rng, 0.08f);
  const float t = 0.02f;
  b.Box({-s.w / 2, 0, -s.d / 2}, {-s.w / 2 + t, s.h, s.d / 2}, wood, B::kNegY);
  b.Box({s.w / 2 - t, 0, -s.d / 2}, {s.w / 2, s.h, s.d / 2}, wood, B::kNegY);
  b.Box({-s.w / 2 + t, 0, -s.d / 2}, {s.w / 2 - t, s.h, -s.d / 2 + 0.01f}, Shade(wood, 0.8f), B::kNegY);
  const int shelves = std::max(3, static_cast<int>(s.h / 0.36f));
  const float pitch = (s.h - t) / shelves;
  for (int i = 0; i <= shelves; ++i) {
    const float y = i * pitch;
    b.Box({-s.w / 2 + t, y, -s.d / 2 + 0.01f}, {s.w / 2 - t, y + t, s.d / 2}, wood, i == 0 ? B::kNegY : 0);
    if (i == shelves) break;
    // Books: a run of thin boxes with gaps, filling 50-90 % of the shelf.
    float x = -s.w / 2 + t + U(rng, 0.0f, 0.15f);
    const float end = s.w / 2 - t - U(rng, 0.05f, 0.25f);
    while (x < end) {
      const float bw = U(rng, 0.02f, 0.05f), bh = std::min(pitch - t - 0.02f, U(rng, 0.16f, 0.3f));
      if (x + bw > end) break;
      b.Box({x, y + t, -s.d / 2 + 0.03f}, {x + bw, y + t + bh, s.d / 2 - U(rng, 0.02f, 0.06f)},
            Jitter(Pick(kBooks, rng), rng, 0.1f), B::kNegY);
      x += bw + (rng.Uniform() < 0.1 ? U(rng, 0.03f, 0.1f) : 0.002f);
    }
  }
}

void BuildWashingMachine(const ModelSize& s, CounterRng& rng, B& b) {
  const Rgb white = Jitter({238, 238, 236}, rng, 0.02f);
  const float zf = s.d / 2 - 0.02f;
  b.Box({-s.w / 2, 0, -s.d / 2}, {s.w / 2, s.h, zf}, white, B::kNegY);
  b.Box({-s.w / 2 + 0.02f, s.h - 0.12f, zf}, {s.w / 2 - 0.02f, s.h - 0.02f, zf + 0.01f}, Shade(white, 0.9f), B::kNegZ);
  b.Cylinder({0, s.h * 0.45f, zf}, Axis::kZ, 0.02f, 0.2f, 0.2f, 16, Shade(kSteel, 0.9f));
  b.Cylinder({0, s.h * 0.45f, zf + 0.02f}, Axis::kZ, 0.001f, 0.15f, 0.15f, 16, kScreen);
}

void BuildStool(const ModelSize& s, CounterRng& rng, B& b) {
  const Rgb wood = Jitter(Pick(kWoods, rng), rng, 0.08f);
  const float r = std::min(s.w, s.d) / 2;
  Legs(b, s.w * 0.85f, s.d * 0.85f, 0.03f, 0.0f, 0, s.h - 0.04f, Shade(wood, 0.85f));
  b.Cylinder({0, s.h - 0.04f, 0}, Axis::kY, 0.04f, r, r, 12, wood);
}

void BuildFloorLamp(const ModelSize& s, CounterRng& rng, B& b) {
  const Rgb metal = rng.Uniform() < 0.5 ? kDark : kSteel;
  const Rgb shade = Jitter({236, 226, 200}, rng, 0.05f);
  const float r = std::min(s.w, s.d) / 2;
  b.Cylinder({0, 0, 0}, Axis::kY, 0.03f, r * 0.7f, r * 0.7f, 12, metal);
  b.Cylinder({0, 0.03f, 0}, Axis::kY, s.h - 0.33f, 0.012f, 0.012f, 6, metal);
  b.Cone({0, s.h - 0.32f, 0}, 0.32f, r, r * 0.6f, 12, shade);
}

void BuildCeilingLamp(const ModelSize& s, CounterRng& rng, B& b) {
  const Rgb shade = Jitter({240, 232, 210}, rng, 0.05f);
  const float r = std::min(s.w, s.d) / 2, shade_h = std::min(0.22f, s.h * 0.6f);
  b.Cone({0, 0, 0}, shade_h, r, r * 0.45f, 12, shade);
  b.Cylinder({0, shade_h, 0}, Axis::kY, s.h - shade_h, 0.006f, 0.006f, 5, kDark);
}

void BuildTrashCan(const ModelSize& s, CounterRng& rng, B& b) {
  const Rgb colors[] = {{186, 188, 192}, {40, 40, 44}, {230, 230, 228}, {70, 110, 160}};
  const Rgb c = Jitter(Pick(colors, rng), rng, 0.05f);
  const float r = std::min(s.w, s.d) / 2;
  b.Cone({0, 0, 0}, s.h - 0.02f, r * 0.85f, r, 12, c);
  b.Cylinder({0, s.h - 0.02f, 0}, Axis::kY, 0.02f, r, r, 12, Shade(c, 0.8f));
}

void BuildMicrowave(const ModelSize& s, CounterRng& rng, B& b) {
  const Rgb shell = rng.Uniform() < 0.5 ? Jitter(kSteel, rng, 0.04f) : Jitter({30, 30, 34}, rng, 0.05f);
  b.Box({-s.w / 2, 0, -s.d / 2}, {s.w / 2, s.h, s.d / 2 - 0.005f}, shell, B::kNegY);
  b.Quad({-s.w / 2 + 0.03f, 0.04f, s.d / 2 - 0.004f}, {s.w * 0.2f, 0.04f, s.d / 2 - 0.004f},
         {s.w * 0.2f, s.h - 0.04f, s.d / 2 - 0.004f}, {-s.w / 2 + 0.03f, s.h - 0.04f, s.d / 2 - 0.004f}, {0, 0, 1},
         kScreen);
}

// Wall-mounted flat things: the back lies on the wall (local z = -d/2), y from 0 (bottom edge) to h.
void BuildPicture(const ModelSize& s, CounterRng& rng, B& b) {
  const Rgb frame = Jitter(Pick(kWoods, rng), rng, 0.1f);
  b.Box({-s.w / 2, 0, -s.d / 2}, {s.w / 2, s.h, s.d / 2}, frame, B::kNegZ);
  const float m = 0.04f, z = s.d / 2 + 0.001f;
  // Canvas: two or three colour bands, like an abstract print or a landscape.
  const int bands = 2 + static_cast<int>(rng.UniformInt(2));
  const float bh = (s.h - 2 * m) / bands;
  for (int i = 0; i < bands; ++i) {
    const Rgb c{static_cast<uint8_t>(rng.UniformInt(200) + 40), static_cast<uint8_t>(rng.UniformInt(200) + 40),
                static_cast<uint8_t>(rng.UniformInt(200) + 40)};
    b.Quad({-s.w / 2 + m, m + i * bh, z}, {s.w / 2 - m, m + i * bh, z}, {s.w / 2 - m, m + (i + 1) * bh, z},
           {-s.w / 2 + m, m + (i + 1) * bh, z}, {0, 0, 1}, c);
  }
}

void BuildMirror(const ModelSize& s, CounterRng& rng, B& b) {
  b.Box({-s.w / 2, 0, -s.d / 2}, {s.w / 2, s.h, s.d / 2}, Jitter(kSteel, rng, 0.05f), B::kNegZ);
  const float m = 0.02f, z = s.d / 2 + 0.001f;
  b.Quad({-s.w / 2 + m, m, z}, {s.w / 2 - m, m, z}, {s.w / 2 - m, s.h - m, z}, {-s.w / 2 + m, s.h - m, z}, {0, 0, 1},
         Jitter({200, 214, 222}, rng, 0.03f));
}

void BuildWindow(const ModelSize& s, CounterRng& rng, B& b) {
  const Rgb frame = rng.Uniform() < 0.7 ? Jitter({240, 240, 238}, rng, 0.02f) : Jitter(Pick(kWoods, rng), rng, 0.05f);
  const Rgb sky = Jitter({168, 200, 228}, rng, 0.05f);
  const float f = 0.05f, z0 = -s.d / 2, z1 = s.d / 2;
  b.Quad({-s.w / 2, 0, z0 + 0.002f}, {s.w / 2, 0, z0 + 0.002f}, {s.w / 2, s.h, z0 + 0.002f},
         {-s.w / 2, s.h, z0 + 0.002f}, {0, 0, 1}, sky);
  b.Box({-s.w / 2, 0, z0}, {s.w / 2, f, z1}, frame, B::kNegZ);  // sill
  b.Box({-s.w / 2, s.h - f, z0}, {s.w / 2, s.h, z1}, frame, B::kNegZ);
  b.Box({-s.w / 2, f, z0}, {-s.w / 2 + f, s.h - f, z1}, frame, B::kNegZ);
  b.Box({s.w / 2 - f, f, z0}, {s.w / 2, s.h - f, z1}, frame, B::kNegZ);
  b.Box({-0.02f, f, z0}, {0.02f, s.h - f, z1}, frame, B::kNegZ);  // mullion
}

void BuildDoor(const ModelSize& s, CounterRng& rng, B& b) {
  const Rgb wood = Jitter(Pick(kWoods, rng), rng, 0.08f);
  b.Box({-s.w / 2, 0, -s.d / 2}, {s.w / 2, s.h, s.d / 2}, wood, B::kNegZ | B::kNegY);
  for (int i = 0; i < 2; ++i) {  // two recessed-looking panels
    const float y0 = 0.15f + i * (s.h * 0.45f), y1 = y0 + s.h * 0.38f;
    b.Quad({-s.w / 2 + 0.12f, y0, s.d / 2 + 0.001f}, {s.w / 2 - 0.12f, y0, s.d / 2 + 0.001f},
           {s.w / 2 - 0.12f, y1, s.d / 2 + 0.001f}, {-s.w / 2 + 0.12f, y1, s.d / 2 + 0.001f}, {0, 0, 1},
           Shade(wood, 0.9f));
  }
  b.Box({s.w / 2 - 0.12f, 1.0f, s.d / 2}, {s.w / 2 - 0.06f, 1.03f, s.d / 2 + 0.05f}, kSteel, B::kNegZ);
}

}  // namespace

Rgb Jitter(const Rgb& color, CounterRng& rng, float amount) {
  Rgb out;
  for (int i = 0; i < 3; ++i) {
    const float f = 1.0f + U(rng, -amount, amount);
    out[i] = static_cast<uint8_t>(std::clamp(std::lround(color[i] * f), 0l, 255l));
  }
  return out;
}

const std::vector<ModelInfo>& Models() { return kModels; }

const ModelInfo* FindModel(const std::string& name) {
  for (const ModelInfo& m : kModels) {
    if (name == m.name) return &m;
  }
  return nullptr;
}

ModelSize SampleModelSize(const ModelInfo& model, CounterRng& rng, float room_area_m2) {
  ModelSize s{U(rng, model.width_m.lo, model.width_m.hi), U(rng, model.depth_m.lo, model.depth_m.hi),
              U(rng, model.height_m.lo, model.height_m.hi)};
  const std::string name = model.name;
  if (name == "bed") {
    // Mattress standards + 0.05-0.1 m frame: twin 0.97, full 1.37, queen 1.52, king 1.93 m wide.
    static const float kTwin[] = {1.02f, 1.45f}, kLarge[] = {1.60f, 2.03f};
    const float* pick = room_area_m2 >= 12.5f ? kLarge : kTwin;
    s.w = pick[rng.UniformInt(2)];
  } else if (name == "sofa") {
    s.w = room_area_m2 >= 16 ? U(rng, 1.8f, 2.3f) : U(rng, 1.45f, 1.8f);
  } else if (name == "table") {
    s.w = room_area_m2 >= 14 ? U(rng, 1.5f, 1.8f) : U(rng, 1.2f, 1.5f);
  } else if (name == "plant") {
    s.d = s.w;
  } else if (name == "small_plant" || name == "stool" || name == "trash_can" || name == "floor_lamp" ||
             name == "ceiling_lamp" || name == "shower") {
    s.d = s.w;
  } else if (name == "tv_monitor") {
    s.h = std::max(s.h, 0.12f + s.w * 0.5625f);
  } else if (name == "wall_tv") {
    s.h = s.w * 0.5625f;
  }
  return s;
}

void BuildModel(const ModelInfo& model, const ModelSize& s, CounterRng& rng, MeshBuilder& b) {
  const std::string name = model.name;
  if (name == "chair") return BuildChair(s, rng, b);
  if (name == "armchair") return BuildArmchair(s, rng, b);
  if (name == "sofa") return BuildSofa(s, rng, b);
  if (name == "bed") return BuildBed(s, rng, b);
  if (name == "toilet") return BuildToilet(s, rng, b);
  if (name == "tv_monitor") return BuildTv(s, rng, b, true);
  if (name == "wall_tv") return BuildTv(s, rng, b, false);
  if (name == "plant" || name == "small_plant") return BuildPlant(s, rng, b);
  if (name == "table" || name == "side_table") return BuildTable(s, rng, b, false);
  if (name == "coffee_table") return BuildTable(s, rng, b, true);
  if (name == "cabinet") {
    const Rgb body = Jitter(Pick(kWoods, rng), rng, 0.08f);
    const Rgb top = Shade(body, 1.05f);
    return BuildCabinetBody(s, rng, b, s.w > 1.2f ? 3 : 2, 1, false, body, &top);
  }
  if (name == "tv_stand") {
    const Rgb body = Jitter(Pick(kWoods, rng), rng, 0.08f);
    const Rgb top = Shade(body, 1.05f);
    return BuildCabinetBody(s, rng, b, s.w > 1.5f ? 3 : 2, 1, true, body, &top);
  }
  if (name == "nightstand") {
    const Rgb body = Jitter(Pick(kWoods, rng), rng, 0.08f);
    const Rgb top = Shade(body, 1.05f);
    return BuildCabinetBody(s, rng, b, 1, 2, false, body, &top);
  }
  if (name == "chest_of_drawers") {
    const Rgb body = Jitter(Pick(kWoods, rng), rng, 0.08f);
    const Rgb top = Shade(body, 1.05f);
    return BuildCabinetBody(s, rng, b, s.w > 1.1f ? 2 : 1, s.h > 0.9f ? 4 : 3, false, body, &top);
  }
  if (name == "wardrobe") {
    const Rgb body = rng.Uniform() < 0.7 ? Jitter(Pick(kWoods, rng), rng, 0.08f) : Jitter({236, 236, 232}, rng, 0.02f);
    return BuildCabinetBody(s, rng, b, s.w > 1.4f ? 3 : 2, 1, false, body, nullptr);
  }
  if (name == "sink") return BuildSinkVanity(s, rng, b);
  if (name == "kitchen_sink") return BuildKitchenSink(s, rng, b);
  if (name == "bathtub") return BuildBathtub(s, rng, b);
  if (name == "shower") return BuildShower(s, rng, b);
  if (name == "counter") return BuildCounter(s, rng, b);
  if (name == "refrigerator") return BuildRefrigerator(s, rng, b);
  if (name == "oven") return BuildOven(s, rng, b);
  if (name == "desk") return BuildDesk(s, rng, b);
  if (name == "bookshelf") return BuildBookshelf(s, rng, b);
  if (name == "washing_machine") return BuildWashingMachine(s, rng, b);
  if (name == "stool") return BuildStool(s, rng, b);
  if (name == "floor_lamp") return BuildFloorLamp(s, rng, b);
  if (name == "ceiling_lamp") return BuildCeilingLamp(s, rng, b);
  if (name == "trash_can") return BuildTrashCan(s, rng, b);
  if (name == "microwave") return BuildMicrowave(s, rng, b);
  if (name == "picture") return BuildPicture(s, rng, b);
  if (name == "mirror") return BuildMirror(s, rng, b);
  if (name == "window") return BuildWindow(s, rng, b);
  if (name == "door") return BuildDoor(s, rng, b);
}

}  // namespace bn::house
