#include "src/gen/house_config.h"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <set>
#include <sstream>

#include "src/gen/house_furniture.h"

namespace bn {
namespace {

using house::FindModel;
using house::ModelKind;

// Error context "<file>:<line>: <field>: ".
std::string Where(const std::string& source, const YAML::Node& node, const std::string& field) {
  std::ostringstream s;
  s << source;
  if (node.IsDefined() && node.Mark().line >= 0) s << ":" << node.Mark().line + 1;
  s << ": " << field;
  return s.str();
}

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  Status KnownKeys(const YAML::Node& map, const std::string& field, const std::set<std::string>& keys) {
    if (!map.IsMap()) return ParseError(Where(source_, map, field) + ": expected a map");
    for (const auto& kv : map) {
      const std::string key = kv.first.as<std::string>();
      if (!keys.count(key)) return ParseError(Where(source_, kv.first, field + "." + key) + ": unknown key");
    }
    return Status::Ok();
  }

  template <class T>
  Status Scalar(const YAML::Node& node, const std::string& field, T* out) {
    if (!node.IsScalar()) return ParseError(Where(source_, node, field) + ": expected a scalar");
    try {
      *out = node.as<T>();
    } catch (const YAML::Exception&) {
      return ParseError(Where(source_, node, field) + ": cannot read '" + node.Scalar() + "'");
    }
    return Status::Ok();
  }

  // [lo, hi] or a single value for both; `ordered` requires lo <= hi (false for (x, z) pairs).
  template <class R, class T>
  Status Range(const YAML::Node& node, const std::string& field, R* out, bool ordered = true) {
    if (node.IsScalar()) {
      T v{};
      BN_RETURN_IF_ERROR(Scalar(node, field, &v));
      out->lo = out->hi = v;
      return Status::Ok();
    }
    if (!node.IsSequence() || node.size() != 2) {
      return ParseError(Where(source_, node, field) + ": expected [lo, hi]");
    }
    BN_RETURN_IF_ERROR(Scalar(node[0], field, &out->lo));
    BN_RETURN_IF_ERROR(Scalar(node[1], field, &out->hi));
    if (ordered && out->lo > out->hi) return InvalidArgument(Where(source_, node, field) + ": lo > hi");
    return Status::Ok();
  }

  Status Positive(const YAML::Node& node, const std::string& field, double v) {
    if (!(v > 0)) return InvalidArgument(Where(source_, node, field) + ": must be > 0");
    return Status::Ok();
  }
  Status Probability(const YAML::Node& node, const std::string& field, double v) {
    if (!(v >= 0 && v <= 1)) return InvalidArgument(Where(source_, node, field) + ": must be in [0, 1]");
    return Status::Ok();
  }

  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

Result<PlaceMode> ParsePlace(const std::string& s) {
  static const std::pair<const char*, PlaceMode> kModes[] = {
      {"wall", PlaceMode::kWall},      {"corner", PlaceMode::kCorner}, {"center", PlaceMode::kCenter},
      {"on", PlaceMode::kOn},          {"beside", PlaceMode::kBeside}, {"front", PlaceMode::kFront},
      {"around", PlaceMode::kAround},  {"hang", PlaceMode::kHang},     {"window", PlaceMode::kWindow},
      {"ceiling", PlaceMode::kCeiling}};
  for (const auto& [name, mode] : kModes) {
    if (s == name) return mode;
  }
  return InvalidArgument("unknown place '" + s +
                         "' (wall, corner, center, on, beside, front, around, hang, window, ceiling)");
}

bool NeedsParent(PlaceMode m) {
  return m == PlaceMode::kOn || m == PlaceMode::kBeside || m == PlaceMode::kFront || m == PlaceMode::kAround;
}

bool PlaceFitsKind(PlaceMode m, ModelKind k) {
  switch (k) {
    case ModelKind::kFloor:
      return m == PlaceMode::kWall || m == PlaceMode::kCorner || m == PlaceMode::kCenter || m == PlaceMode::kBeside ||
             m == PlaceMode::kFront || m == PlaceMode::kAround;
    case ModelKind::kSurface: return m == PlaceMode::kOn;
    case ModelKind::kWall: return m == PlaceMode::kHang || m == PlaceMode::kWindow;
    case ModelKind::kCeiling: return m == PlaceMode::kCeiling;
  }
  return false;
}

Status ParseObject(Reader& r, const YAML::Node& node, const std::string& field, ObjectRule* rule) {
  BN_RETURN_IF_ERROR(r.KnownKeys(node, field, {"category", "model", "prob", "count", "place", "on", "clearance_m"}));
  if (!node["category"]) return ParseError(Where(r.source(), node, field) + ": missing 'category'");
  BN_RETURN_IF_ERROR(r.Scalar(node["category"], field + ".category", &rule->category));
  rule->model = rule->category;
  if (node["model"]) BN_RETURN_IF_ERROR(r.Scalar(node["model"], field + ".model", &rule->model));
  if (node["prob"]) {
    BN_RETURN_IF_ERROR(r.Scalar(node["prob"], field + ".prob", &rule->probability));
    BN_RETURN_IF_ERROR(r.Probability(node["prob"], field + ".prob", rule->probability));
  }
  if (node["count"]) {
    BN_RETURN_IF_ERROR((r.Range<RangeI, int>(node["count"], field + ".count", &rule->count)));
    if (rule->count.lo < 1)
      return InvalidArgument(Where(r.source(), node["count"], field + ".count") + ": must be >= 1");
  }
  if (!node["place"]) return ParseError(Where(r.source(), node, field) + ": missing 'place'");
  std::string place;
  BN_RETURN_IF_ERROR(r.Scalar(node["place"], field + ".place", &place));
  Result<PlaceMode> mode = ParsePlace(place);
  if (!mode.ok())
    return InvalidArgument(Where(r.source(), node["place"], field + ".place") + ": " + mode.status().message());
  rule->place = *mode;
  if (node["on"]) {
    const YAML::Node on = node["on"];
    if (on.IsScalar()) {
      rule->parents.push_back(on.as<std::string>());
    } else if (on.IsSequence()) {
      for (const auto& p : on) {
        std::string s;
        BN_RETURN_IF_ERROR(r.Scalar(p, field + ".on", &s));
        rule->parents.push_back(s);
      }
    } else {
      return ParseError(Where(r.source(), on, field + ".on") + ": expected a category or a list of categories");
    }
  }
  if (node["clearance_m"]) {
    BN_RETURN_IF_ERROR(r.Scalar(node["clearance_m"], field + ".clearance_m", &rule->clearance_m));
    if (rule->clearance_m < 0)
      return InvalidArgument(Where(r.source(), node["clearance_m"], field + ".clearance_m") + ": must be >= 0");
  }
  const house::ModelInfo* model = FindModel(rule->model);
  if (!model) {
    return InvalidArgument(Where(r.source(), node["model"] ? node["model"] : node["category"], field + ".model") +
                           ": unknown model '" + rule->model +
                           "' (set 'model' for categories without a model of the same name)");
  }
  if (!PlaceFitsKind(rule->place, model->kind)) {
    return InvalidArgument(Where(r.source(), node["place"], field + ".place") + ": model '" + rule->model +
                           "' cannot be placed '" + place + "'");
  }
  if (NeedsParent(rule->place) && rule->parents.empty()) {
    return InvalidArgument(Where(r.source(), node, field) + ": place '" + place + "' needs 'on' (parent categories)");
  }
  if (!NeedsParent(rule->place) && !rule->parents.empty()) {
    return InvalidArgument(Where(r.source(), node["on"], field + ".on") + ": only on/beside/front/around take parents");
  }
  return Status::Ok();
}

Status ParseRoomType(Reader& r, const YAML::Node& node, const std::string& field, RoomTypeSpec* spec) {
  BN_RETURN_IF_ERROR(
      r.KnownKeys(node, field, {"name", "zone", "area_m2", "min_side_m", "count", "weight", "leaf", "objects"}));
  if (!node["name"]) return ParseError(Where(r.source(), node, field) + ": missing 'name'");
  BN_RETURN_IF_ERROR(r.Scalar(node["name"], field + ".name", &spec->name));
  const std::string f = "room_types." + spec->name;
  if (node["zone"]) {
    std::string zone;
    BN_RETURN_IF_ERROR(r.Scalar(node["zone"], f + ".zone", &zone));
    if (zone == "public")
      spec->zone = RoomZone::kPublic;
    else if (zone == "private")
      spec->zone = RoomZone::kPrivate;
    else if (zone == "hall")
      spec->zone = RoomZone::kHall;
    else
      return InvalidArgument(Where(r.source(), node["zone"], f + ".zone") + ": expected public, private or hall");
  }
  if (node["area_m2"]) BN_RETURN_IF_ERROR((r.Range<RangeF, float>(node["area_m2"], f + ".area_m2", &spec->area_m2)));
  if (node["min_side_m"]) BN_RETURN_IF_ERROR(r.Scalar(node["min_side_m"], f + ".min_side_m", &spec->min_side_m));
  if (node["count"]) BN_RETURN_IF_ERROR((r.Range<RangeI, int>(node["count"], f + ".count", &spec->count)));
  if (node["weight"]) BN_RETURN_IF_ERROR(r.Scalar(node["weight"], f + ".weight", &spec->weight));
  if (node["leaf"]) BN_RETURN_IF_ERROR(r.Scalar(node["leaf"], f + ".leaf", &spec->leaf));
  if (spec->zone != RoomZone::kHall) {
    BN_RETURN_IF_ERROR(r.Positive(node["area_m2"], f + ".area_m2", spec->area_m2.lo));
  }
  BN_RETURN_IF_ERROR(r.Positive(node["min_side_m"], f + ".min_side_m", spec->min_side_m));
  if (spec->count.lo < 0) return InvalidArgument(Where(r.source(), node["count"], f + ".count") + ": must be >= 0");
  if (spec->weight < 0) return InvalidArgument(Where(r.source(), node["weight"], f + ".weight") + ": must be >= 0");
  if (node["objects"]) {
    const YAML::Node objects = node["objects"];
    if (!objects.IsSequence()) return ParseError(Where(r.source(), objects, f + ".objects") + ": expected a list");
    std::set<std::string> placed;  // categories of earlier rules: parents must come first
    for (size_t i = 0; i < objects.size(); ++i) {
      ObjectRule rule;
      const std::string of = f + ".objects[" + std::to_string(i) + "]";
      BN_RETURN_IF_ERROR(ParseObject(r, objects[i], of, &rule));
      for (const std::string& p : rule.parents) {
        if (!placed.count(p)) {
          return InvalidArgument(Where(r.source(), objects[i]["on"], of + ".on") + ": parent '" + p +
                                 "' is not placed by an earlier rule of this room type");
        }
      }
      placed.insert(rule.category);
      spec->objects.push_back(std::move(rule));
    }
  }
  return Status::Ok();
}

Status ParseHouse(Reader& r, const YAML::Node& node, HouseConfig* c) {
  BN_RETURN_IF_ERROR(r.KnownKeys(
      node, "house",
      {"rooms", "footprint_min_m", "footprint_max_m", "fixed_footprint_m", "wall_thickness_m", "wall_height_m",
       "door_width_m", "door_height_m", "open_passage_width_m", "open_plan_probability", "extra_door_probability",
       "max_extra_doors", "hallway_probability", "agent_radius_m", "door_clearance_m"}));
  auto range_f = [&](const char* key, RangeF* out, bool ordered = true) -> Status {
    if (!node[key]) return Status::Ok();
    BN_RETURN_IF_ERROR((r.Range<RangeF, float>(node[key], std::string("house.") + key, out, ordered)));
    return r.Positive(node[key], std::string("house.") + key, out->lo);
  };
  auto scalar_p = [&](const char* key, double* out) -> Status {
    if (!node[key]) return Status::Ok();
    BN_RETURN_IF_ERROR(r.Scalar(node[key], std::string("house.") + key, out));
    return r.Probability(node[key], std::string("house.") + key, *out);
  };
  auto scalar_f = [&](const char* key, float* out) -> Status {
    if (!node[key]) return Status::Ok();
    BN_RETURN_IF_ERROR(r.Scalar(node[key], std::string("house.") + key, out));
    return r.Positive(node[key], std::string("house.") + key, *out);
  };
  if (node["rooms"]) {
    BN_RETURN_IF_ERROR((r.Range<RangeI, int>(node["rooms"], "house.rooms", &c->rooms)));
    if (c->rooms.lo < 2) return InvalidArgument(Where(r.source(), node["rooms"], "house.rooms") + ": must be >= 2");
  }
  BN_RETURN_IF_ERROR(range_f("footprint_min_m", &c->footprint_min_m, false));
  BN_RETURN_IF_ERROR(range_f("footprint_max_m", &c->footprint_max_m, false));
  if (node["fixed_footprint_m"]) {
    RangeF fixed;
    const YAML::Node n = node["fixed_footprint_m"];
    if (!n.IsSequence() || n.size() != 2)
      return ParseError(Where(r.source(), n, "house.fixed_footprint_m") + ": expected [x, z]");
    BN_RETURN_IF_ERROR(r.Scalar(n[0], "house.fixed_footprint_m", &fixed.lo));
    BN_RETURN_IF_ERROR(r.Scalar(n[1], "house.fixed_footprint_m", &fixed.hi));
    c->fixed_footprint_x_m = fixed.lo;
    c->fixed_footprint_z_m = fixed.hi;
  }
  BN_RETURN_IF_ERROR(range_f("wall_thickness_m", &c->wall_thickness_m));
  BN_RETURN_IF_ERROR(range_f("wall_height_m", &c->wall_height_m));
  BN_RETURN_IF_ERROR(range_f("door_width_m", &c->door_width_m));
  BN_RETURN_IF_ERROR(scalar_f("door_height_m", &c->door_height_m));
  BN_RETURN_IF_ERROR(range_f("open_passage_width_m", &c->open_passage_width_m));
  BN_RETURN_IF_ERROR(scalar_p("open_plan_probability", &c->open_plan_probability));
  BN_RETURN_IF_ERROR(scalar_p("extra_door_probability", &c->extra_door_probability));
  if (node["max_extra_doors"])
    BN_RETURN_IF_ERROR(r.Scalar(node["max_extra_doors"], "house.max_extra_doors", &c->max_extra_doors));
  BN_RETURN_IF_ERROR(scalar_p("hallway_probability", &c->hallway_probability));
  BN_RETURN_IF_ERROR(scalar_f("agent_radius_m", &c->agent_radius_m));
  BN_RETURN_IF_ERROR(scalar_f("door_clearance_m", &c->door_clearance_m));
  return Status::Ok();
}

}  // namespace

const char* PlaceModeName(PlaceMode mode) {
  switch (mode) {
    case PlaceMode::kWall: return "wall";
    case PlaceMode::kCorner: return "corner";
    case PlaceMode::kCenter: return "center";
    case PlaceMode::kOn: return "on";
    case PlaceMode::kBeside: return "beside";
    case PlaceMode::kFront: return "front";
    case PlaceMode::kAround: return "around";
    case PlaceMode::kHang: return "hang";
    case PlaceMode::kWindow: return "window";
    case PlaceMode::kCeiling: return "ceiling";
  }
  return "?";
}

const std::vector<std::string>& GoalCategories() {
  static const std::vector<std::string> kGoals = {"chair", "bed", "plant", "toilet", "tv_monitor", "sofa"};
  return kGoals;
}

const RoomTypeSpec* HouseConfig::FindRoomType(const std::string& name) const {
  for (const RoomTypeSpec& t : room_types) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

Status ValidateHouseConfig(const HouseConfig& c) {
  const std::string& src = c.source;
  auto bad = [&](const std::string& field, const std::string& what) {
    return InvalidArgument(src + ": " + field + ": " + what);
  };
  if (c.room_types.empty()) return bad("room_types", "no room types");
  // Below 5 mm a house would have hundreds of millions of triangles.
  if (!(c.detail_edge_m == 0 || (c.detail_edge_m >= 0.005f && c.detail_edge_m <= 10.f))) {
    return InvalidArgument("detail edge (--detail-edge-m) must be 0 (off) or in [0.005, 10] m, got " +
                           std::to_string(c.detail_edge_m));
  }
  if (c.rooms.lo < 2 || c.rooms.lo > c.rooms.hi) return bad("house.rooms", "need 2 <= lo <= hi");
  if (c.footprint_min_m.lo > c.footprint_max_m.lo || c.footprint_min_m.hi > c.footprint_max_m.hi) {
    return bad("house.footprint_min_m", "larger than footprint_max_m");
  }
  if ((c.fixed_footprint_x_m > 0) != (c.fixed_footprint_z_m > 0) || c.fixed_footprint_x_m < 0) {
    return bad("house.fixed_footprint_m", "both sides must be > 0 (or both 0 for none)");
  }
  if (c.wall_thickness_m.hi > 0.4f) return bad("house.wall_thickness_m", "thicker than 0.4 m");
  if (c.door_height_m >= c.wall_height_m.lo) return bad("house.door_height_m", "not below the lowest wall height");
  if (c.door_width_m.lo < 2 * c.agent_radius_m + 0.05f) {
    return bad("house.door_width_m", "narrower than the agent diameter + 0.05 m");
  }
  if (c.door_clearance_m < 2 * c.agent_radius_m)
    return bad("house.door_clearance_m", "shorter than the agent diameter");
  if (c.max_extra_doors < 0) return bad("house.max_extra_doors", "must be >= 0");
  std::set<std::string> names;
  int min_rooms = 0, max_rooms = 0, halls = 0, non_leaf_min = 0;
  for (const RoomTypeSpec& t : c.room_types) {
    const std::string f = "room_types." + t.name;
    if (!names.insert(t.name).second) return bad(f, "duplicate room type");
    if (t.count.lo < 0 || t.count.lo > t.count.hi) return bad(f + ".count", "need 0 <= lo <= hi");
    if (t.zone == RoomZone::kHall) {
      ++halls;
      if (t.count.hi > 1) return bad(f + ".count", "at most one hallway per house");
    } else {
      if (!(t.area_m2.lo > 0) || t.area_m2.lo > t.area_m2.hi) return bad(f + ".area_m2", "need 0 < lo <= hi");
      if (t.min_side_m * t.min_side_m > t.area_m2.hi * 1.01f)
        return bad(f + ".min_side_m", "min_side_m^2 exceeds the largest area");
      min_rooms += t.count.lo;
      max_rooms += t.count.hi;
      if (!t.leaf) non_leaf_min += t.count.lo;
    }
    for (size_t i = 0; i < t.objects.size(); ++i) {
      const ObjectRule& o = t.objects[i];
      const std::string of = f + ".objects[" + std::to_string(i) + "]";
      const house::ModelInfo* m = FindModel(o.model);
      if (!m) return bad(of + ".model", "unknown model '" + o.model + "'");
      if (!PlaceFitsKind(o.place, m->kind))
        return bad(of + ".place", "model '" + o.model + "' cannot be placed that way");
      if (o.probability < 0 || o.probability > 1) return bad(of + ".prob", "must be in [0, 1]");
      if (o.count.lo < 1 || o.count.lo > o.count.hi) return bad(of + ".count", "need 1 <= lo <= hi");
      if (NeedsParent(o.place) != !o.parents.empty())
        return bad(of + ".on", "parents needed exactly for on/beside/front/around");
      for (const std::string& p : o.parents) {
        bool earlier = false;
        for (size_t j = 0; j < i; ++j) earlier |= t.objects[j].category == p;
        if (!earlier) return bad(of + ".on", "parent '" + p + "' is not placed by an earlier rule");
      }
    }
  }
  if (halls > 1) return bad("room_types", "more than one hall room type");
  if (min_rooms > c.rooms.hi) return bad("house.rooms", "the room types' minimum counts exceed rooms.hi");
  if (max_rooms + halls < c.rooms.lo) return bad("house.rooms", "the room types' maximum counts cannot reach rooms.lo");
  if (non_leaf_min < 1) return bad("room_types", "need at least one non-leaf room type with count.lo >= 1");
  return Status::Ok();
}

Result<HouseConfig> ParseHouseConfig(const std::string& yaml_text, const std::string& source) {
  HouseConfig c;
  c.source = source;
  Reader r(source);
  try {
    const YAML::Node root = YAML::Load(yaml_text);
    if (!root.IsMap()) return ParseError(source + ": expected a map with 'house' and 'room_types'");
    BN_RETURN_IF_ERROR(r.KnownKeys(root, "<root>", {"house", "room_types"}));
    if (root["house"]) BN_RETURN_IF_ERROR(ParseHouse(r, root["house"], &c));
    const YAML::Node types = root["room_types"];
    if (!types) return ParseError(source + ": missing 'room_types'");
    if (!types.IsSequence()) return ParseError(Where(source, types, "room_types") + ": expected a list");
    for (size_t i = 0; i < types.size(); ++i) {
      RoomTypeSpec spec;
      BN_RETURN_IF_ERROR(ParseRoomType(r, types[i], "room_types[" + std::to_string(i) + "]", &spec));
      c.room_types.push_back(std::move(spec));
    }
  } catch (const YAML::Exception& e) {
    return ParseError(source + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  BN_RETURN_IF_ERROR(ValidateHouseConfig(c));
  return c;
}

Result<HouseConfig> LoadHouseConfig(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound(path + ": cannot open house config");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return IoError(path + ": read failed");
  return ParseHouseConfig(text.str(), path);
}

}  // namespace bn
