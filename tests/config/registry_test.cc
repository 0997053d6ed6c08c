#include "brakelab/config/registry.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "brakelab/config/scene_loader.h"

namespace brakelab {
namespace {

// The running controller's parameters as its registry entry describes them.
std::string Describe(const Scene& s) {
  const ControllerType* t = FindControllerType(s.controller.type);
  JsonObject o;
  t->describe(s.controller.params.find(t->name)->second, s, o);
  return o.str();
}

TEST(Registry, GivesEveryControllerTypeAUniqueName) {
  std::set<std::string> names;
  for (const ControllerType& t : ControllerTypes()) EXPECT_TRUE(names.insert(t.name).second);
  EXPECT_EQ(names.size(), ControllerTypeNames().size());
}

TEST(Registry, BuildsAControllerForEveryCompareName) {
  const Scene base = LoadSceneFromString("", "empty.toml");
  for (const std::string& name : CompareNames()) {
    const Scene s = WithController(base, name);
    const auto controller = BuildController(s);
    ASSERT_NE(controller, nullptr) << name;
    // The built controller is the one the name selects: absmc variants carry their observer.
    EXPECT_NE(controller->Name().find(name), std::string::npos)
        << name << " -> " << controller->Name();
  }
}

TEST(Registry, ReadsEachTypesKeysIntoTheParametersItDescribes) {
  // controller_params in summary.json comes from the same entry that read the keys.
  const Scene s = LoadSceneFromString(
      "[controller]\ntype = \"pid\"\n[controller.pid]\nkp = 1234.5\n", "pid.toml");
  const std::string json = Describe(s);
  EXPECT_NE(json.find("\"kp\": 1234.5"), std::string::npos) << json;
}

TEST(Registry, KeepsTheOtherTypesParametersSoCompareCanRunThem) {
  const Scene s = LoadSceneFromString("[controller]\ntype = \"lock\"\nk1 = 777\n", "k.toml");
  const Scene absmc = WithController(s, "ndo");
  EXPECT_NE(Describe(absmc).find("\"k1\": 777"), std::string::npos);
}

TEST(Registry, RefusesAnUnknownControllerTypeListingTheRegisteredOnes) {
  try {
    LoadSceneFromString("[controller]\ntype = \"fuzzy\"\n", "f.toml");
    FAIL() << "accepted";
  } catch (const SceneError& e) {
    for (const std::string& n : ControllerTypeNames()) {
      EXPECT_NE(e.message().find(n), std::string::npos) << e.what();
    }
  }
}

TEST(Registry, BuildsEveryTireModelByName) {
  for (const std::string& name : TireModelNames()) {
    ASSERT_NE(FindTireModelType(name), nullptr) << name;
  }
  EXPECT_EQ(FindTireModelType("no_such_tire"), nullptr);
}

}  // namespace
}  // namespace brakelab
