#pragma once
// configs/house_rooms.yaml, the shipped room table, loaded once per test process.
#include <gtest/gtest.h>

#include <string>

#include "src/gen/house_config.h"

namespace bn::testing {

// The shipped table; an empty config (and a test failure naming the error) when it does not load.
inline const HouseConfig& ShippedHouseConfig() {
  static const HouseConfig* config = [] {
    Result<HouseConfig> c = LoadHouseConfig(std::string(BN_SOURCE_DIR) + "/configs/house_rooms.yaml");
    if (!c.ok()) {
      ADD_FAILURE() << c.status().ToString();
      return new HouseConfig();
    }
    return new HouseConfig(*c);
  }();
  return *config;
}

}  // namespace bn::testing
