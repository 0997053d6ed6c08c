#include "brakelab/config/scene_loader.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "brakelab/tests/support/refusal.h"

namespace brakelab {
namespace {

// Loads `text` and returns the error; fails the test if it loads.
SceneError Refused(const std::string& text, const std::vector<std::string>& sets = {}) {
  return testing::RefusalOf([&] { LoadSceneFromString(text, "bad.toml", sets); }, text);
}

TEST(SceneLoader, RefusesAnUnknownKeyAndSuggestsTheClosest) {
  const SceneError e = Refused("[vehicle]\nmass_kg = 342\nmas_kg = 300\n");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.column(), 1);
  EXPECT_EQ(e.key(), "vehicle.mas_kg");
  EXPECT_NE(std::string(e.what()).find("did you mean 'vehicle.mass_kg'"), std::string::npos)
      << e.what();
}

TEST(SceneLoader, WritesTheTraceAsCsvUnlessTheSceneAsksForNpy) {
  EXPECT_EQ(LoadSceneFromString("", "s.toml").trace_format, TraceFormat::kCsv);
  EXPECT_EQ(LoadSceneFromString("[sim]\ntrace_format = \"npy\"\n", "s.toml").trace_format,
            TraceFormat::kNpy);
  EXPECT_EQ(LoadSceneFromString("", "s.toml", {"sim.trace_format=csv"}).trace_format,
            TraceFormat::kCsv);
}

TEST(SceneLoader, RefusesATraceFormatOtherThanCsvOrNpyAtItsKey) {
  const SceneError e = Refused("[sim]\ntrace_format = \"parquet\"\n");
  EXPECT_EQ(e.key(), "sim.trace_format");
  EXPECT_EQ(e.line(), 2);
  EXPECT_NE(std::string(e.what()).find("expected one of csv, npy, got 'parquet'"),
            std::string::npos)
      << e.what();
  EXPECT_EQ(Refused("[sim]\ntrace_format = 1\n").key(), "sim.trace_format");
}

TEST(SceneLoader, RunsOnBulletUnlessTheSceneNamesAnotherPlant) {
  EXPECT_EQ(LoadSceneFromString("", "s.toml").plant, PlantKind::kBullet);
  EXPECT_EQ(LoadSceneFromString("[sim]\nplant = \"analytic\"\n", "s.toml").plant,
            PlantKind::kAnalytic);
  EXPECT_EQ(LoadSceneFromString("", "s.toml", {"sim.plant=bullet"}).plant, PlantKind::kBullet);
}

TEST(PlantNames, ParseEveryPlantsNameBackToItsKindAndNothingElse) {
  for (const PlantNaming& p : kPlantNames) {
    EXPECT_EQ(ParsePlantName(p.name), p.kind) << p.name;
    EXPECT_STREQ(PlantName(p.kind), p.name);
  }
  EXPECT_EQ(ParsePlantName("Bullet"), std::nullopt);
  EXPECT_EQ(ParsePlantName(""), std::nullopt);
  EXPECT_EQ(PlantNames(), (std::vector<std::string>{"bullet", "analytic"}));
  EXPECT_EQ(PlantNamesText(), "bullet or analytic");
}

TEST(SceneLoader, NamesTheSegmentPathOfABadCoefficient) {
  const SceneError e = Refused(
      "[[road.segments]]\nsurface = \"dry_asphalt\"\n[[road.segments]]\nstart_m = 10.0\n"
      "c1 = 1.0\nc2 = -3.0\nc3 = 0.1\n");
  EXPECT_EQ(e.key(), "road.segments[1].c2");
  EXPECT_EQ(e.line(), 6);
  EXPECT_EQ(e.column(), 6);
}

TEST(SceneLoader, RefusesACarWhoseCgIsAheadOfTheFrontAxleAtTheKey) {
  const SceneError e = Refused("[vehicle]\ntype = \"car\"\ncg_to_front_axle_m = 3.0\n");
  EXPECT_EQ(e.key(), "vehicle.cg_to_front_axle_m");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.column(), 22);
}

TEST(SceneLoader, RefusesACarTrackStiffnessOrSteerFrequencyOutOfRange) {
  EXPECT_EQ(Refused("[vehicle]\ntype = \"car\"\ntrack_width_m = 0\n").key(),
            "vehicle.track_width_m");
  EXPECT_EQ(Refused("[vehicle]\ntype = \"car\"\nsuspension_stiffness_npm = -1\n").key(),
            "vehicle.suspension_stiffness_npm");
  const SceneError f =
      Refused("[vehicle]\ntype = \"car\"\n[steering]\ntype = \"sine\"\nfrequency_hz = -2\n");
  EXPECT_EQ(f.key(), "steering.frequency_hz");
  EXPECT_EQ(f.line(), 5);
}

TEST(SceneLoader, RefusesTheCarsKeysOnTheQuarterCar) {
  EXPECT_EQ(Refused("[steering]\ntype = \"step\"\n").message(), "needs vehicle.type = \"car\"");
  EXPECT_EQ(Refused("[road]\nleft_surface = \"ice\"\n").key(), "road.left_surface");
  EXPECT_EQ(Refused("[vehicle]\nwheelbase_m = 2.5\n").key(), "vehicle.wheelbase_m");
}

TEST(SceneLoader, ReadsASplitMuRoadAsTwoHalvesLeftPositiveY) {
  const Scene s = LoadSceneFromString(
      "[vehicle]\ntype = \"car\"\n[road]\nleft_surface = \"dry_asphalt\"\n"
      "right_surface = \"ice\"\n",
      "split.toml");
  const Road road = BuildRoad(s);
  EXPECT_EQ(road.TireAt(5.0, 0.7).label(), "dry_asphalt");
  EXPECT_EQ(road.TireAt(5.0, -0.7).label(), "ice");
}

TEST(SceneLoader, RefusesAnUnknownSection) {
  const SceneError e = Refused("[vehicel]\nmass_kg = 342\n");
  EXPECT_EQ(e.line(), 1);
  EXPECT_NE(std::string(e.what()).find("did you mean 'vehicle'"), std::string::npos) << e.what();
}

TEST(SceneLoader, RefusesAWrongValueType) {
  const SceneError e = Refused("[vehicle]\n\nmass_kg = \"heavy\"\n");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.column(), 11);
  EXPECT_EQ(e.key(), "vehicle.mass_kg");
  EXPECT_NE(std::string(e.what()).find("expected a number, got a string"), std::string::npos);
}

TEST(SceneLoader, RefusesANonPositiveMass) {
  const SceneError e = Refused("[vehicle]\nmass_kg = -3.0\n");
  EXPECT_EQ(std::string(e.what()), "bad.toml:2:11: vehicle.mass_kg: expected a finite number > 0");
}

TEST(SceneLoader, RefusesANonPositiveRadius) {
  const SceneError e = Refused("[vehicle]\nwheel_radius_m = 0\n");
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.key(), "vehicle.wheel_radius_m");
}

TEST(SceneLoader, RefusesANonFiniteNumber) {
  const SceneError e = Refused("[vehicle]\ninitial_speed_mps = nan\n");
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.key(), "vehicle.initial_speed_mps");
  EXPECT_NE(std::string(e.what()).find("finite"), std::string::npos);
}

TEST(SceneLoader, RefusesANonPositivePhysicsStep) {
  const SceneError e = Refused("[sim]\nphysics_step_s = 0.0\n");
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.key(), "sim.physics_step_s");
}

TEST(SceneLoader, RefusesATomlSyntaxError) {
  const SceneError e = Refused("[vehicle]\nmass_kg = = 3\n");
  EXPECT_EQ(e.line(), 2);
  EXPECT_NE(std::string(e.what()).find("bad.toml:2:"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("syntax"), std::string::npos);
}

TEST(SceneLoader, RefusesAnUnknownSurfaceListingThePresets) {
  const SceneError e = Refused("[road]\nsurface = \"dry_ashpalt\"\n");
  EXPECT_EQ(e.key(), "road.surface");
  EXPECT_NE(std::string(e.what()).find("did you mean 'dry_asphalt'"), std::string::npos)
      << e.what();
}

TEST(SceneLoader, RefusesAMisspelledControllerGainAndSuggestsTheGain) {
  const SceneError e = Refused("[controller]\ntype = \"absmc\"\nkapa = 20\n");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.key(), "controller.kapa");
  EXPECT_NE(std::string(e.what()).find("did you mean 'controller.kappa'"), std::string::npos)
      << e.what();
}

TEST(SceneLoader, RefusesGainsThatBreakTheLyapunovCondition) {
  const SceneError e = Refused("[controller]\ntype = \"absmc\"\nrho1 = 1e-6\nk1 = 1\nk2 = 1\n");
  EXPECT_EQ(e.key(), "controller.rho1");
  EXPECT_EQ(e.line(), 3);
}

TEST(SceneLoader, RefusesAControlPeriodThatIsNotAMultipleOfThePhysicsStep) {
  const SceneError e = Refused("[sim]\nphysics_step_s = 1e-4\ncontrol_period_s = 1.5e-4\n");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.key(), "sim.control_period_s");
}

TEST(SceneLoader, RefusesRoadSegmentsOutOfOrderPointingAtTheSegment) {
  const SceneError e = Refused(
      "[[road.segments]]\nsurface = \"dry_asphalt\"\n\n[[road.segments]]\nstart_m = -5.0\n"
      "surface = \"ice\"\n");
  EXPECT_EQ(e.key().rfind("road.segments", 0), 0u) << e.what();
  EXPECT_GE(e.line(), 1);
}

TEST(SceneLoader, RefusesStepCountsTooLargeForAnInteger) {
  EXPECT_EQ(Refused("[sim]\ncontrol_period_s = 1e33\n").key(), "sim.control_period_s");
  EXPECT_EQ(Refused("[sim]\noutput_period_s = 1e296\n").key(), "sim.output_period_s");
  EXPECT_EQ(Refused("[sim]\nmax_time_s = 1e296\n").key(), "sim.max_time_s");
}

// Every input the fuzzer ever flagged is kept in tests/fuzz/regressions/ and replayed here, so
// the finding stays fixed under the ASan + UBSan stage too (the same property the fuzzer checks).
TEST(SceneLoader, LoadsOrRefusesWithAPositionEveryFuzzerRegression) {
  namespace fs = std::filesystem;
  int replayed = 0;
  for (const auto& entry : fs::directory_iterator(BRAKELAB_SOURCE_DIR "/tests/fuzz/regressions")) {
    ++replayed;
    try {
      LoadScene(entry.path().string());
    } catch (const SceneError& e) {
      EXPECT_GE(e.line(), 1) << entry.path();
      EXPECT_GE(e.column(), 1) << entry.path();
      EXPECT_NE(std::string(e.what()).find(entry.path().string() + ":"), std::string::npos)
          << e.what();
    }
  }
  EXPECT_GE(replayed, 3);
}

TEST(SceneLoader, AppliesASetOverrideWithTheSameValidation) {
  const Scene s = LoadSceneFromString("[vehicle]\nmass_kg = 342\n", "ok.toml",
                                      {"vehicle.initial_speed_mps=30", "road.surface=ice"});
  EXPECT_EQ(s.vehicle.initial_speed_mps, 30.0);
  EXPECT_EQ(s.road.front().preset, "ice");
  const SceneError e = Refused("", {"vehicle.mass_kg=-1"});
  EXPECT_EQ(e.file(), "--set vehicle.mass_kg=-1");
  EXPECT_EQ(e.key(), "vehicle.mass_kg");
}

TEST(SceneLoader, RefusesAnUnknownKeyInASetOverride) {
  const SceneError e = Refused("", {"vehicle.speed=3"});
  EXPECT_EQ(e.file(), "--set vehicle.speed=3");
  EXPECT_EQ(e.key(), "vehicle.speed");
}

TEST(SceneLoader, ReadsAMuJumpRoad) {
  const Scene s = LoadSceneFromString(
      "[[road.segments]]\nsurface = \"dry_asphalt\"\n[[road.segments]]\nstart_m = 12.5\n"
      "surface = \"ice\"\n",
      "ok.toml");
  const Road road = BuildRoad(s);
  EXPECT_EQ(road.TireAt(12.4).label(), "dry_asphalt");
  EXPECT_EQ(road.TireAt(12.5).label(), "ice");
}

TEST(SceneLoader, ReadsCustomCoefficientsAndTabulatedCurves) {
  const Scene c = LoadSceneFromString("[road]\nc1 = 1.0\nc2 = 20.0\nc3 = 0.3\n", "ok.toml");
  EXPECT_NEAR(BuildRoad(c).TireAt(0).Mu(1.0), 1.0 * (1 - std::exp(-20.0)) - 0.3, 1e-12);
  const Scene t = LoadSceneFromString(
      "[tire]\nmodel = \"tabulated\"\nslip = [0.0, 0.1, 1.0]\nmu = [0.0, 0.9, 0.6]\n", "ok.toml");
  EXPECT_DOUBLE_EQ(BuildRoad(t).TireAt(0).Mu(0.05), 0.45);
}

TEST(SceneLoader, AcceptsEveryShippedScene) {
  int n = 0;
  for (const auto& f : std::filesystem::directory_iterator(BRAKELAB_SOURCE_DIR "/scenes")) {
    if (f.path().extension() != ".toml") continue;
    EXPECT_NO_THROW(LoadScene(f.path().string())) << f.path();
    ++n;
  }
  EXPECT_GE(n, 29);
}

}  // namespace
}  // namespace brakelab

// Misleading messages, physical bounds, the step cap and the edge semantics. Each test
// asserts the message and its position.
namespace brakelab {
namespace {

TEST(SceneLoader, SaysASymbolicLinkLoopIsALoopNotAMissingFile) {
  namespace fs = std::filesystem;
  const fs::path d = fs::temp_directory_path() / "brakelab_scene_loader_loop";
  fs::remove_all(d);
  fs::create_directories(d);
  fs::create_symlink(d / "b.toml", d / "a.toml");
  fs::create_symlink(d / "a.toml", d / "b.toml");
  fs::create_symlink(d / "gone.toml", d / "dangling.toml");
  try {
    LoadScene((d / "a.toml").string());
    ADD_FAILURE() << "loaded";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()),
              (d / "a.toml").string() + ":1:1: cannot open: Too many levels of symbolic links");
  }
  try {
    LoadScene((d / "dangling.toml").string());
    ADD_FAILURE() << "loaded";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.message(), "cannot open: a symbolic link to a missing file (" +
                               (d / "gone.toml").string() + ")");
  }
}

TEST(SceneLoader, NamesAMissingBurckhardtCoefficientWithItsSection) {
  const SceneError e = Refused("[road]\nc1 = 1.0\n");
  EXPECT_EQ(
      std::string(e.what()),
      "bad.toml:2:6: road.c2: missing key: custom Burckhardt coefficients take c1, c2 and c3");
  const SceneError s = Refused("[[road.segments]]\nc2 = 20.0\nc3 = 0.3\n");
  EXPECT_EQ(s.key(), "road.segments[0].c1");
  EXPECT_EQ(s.line(), 2);
}

TEST(SceneLoader, BlamesATooLargePhysicsStepOnTheStepAtItsPosition) {
  const SceneError e = Refused("[sim]\nphysics_step_s = 10\n");
  EXPECT_EQ(std::string(e.what()),
            "bad.toml:2:18: sim.physics_step_s: expected a step of at most 0.01 s");
}

TEST(SceneLoader, BlamesAMassBelowTheDefaultWheelMassOnTheMassThatWasSet) {
  // 0x10 is TOML for 16: below the default 20 kg wheel; the user set the mass, not the wheel.
  const SceneError e = Refused("", {"vehicle.mass_kg=0x10"});
  EXPECT_EQ(std::string(e.what()),
            "--set vehicle.mass_kg=0x10:1:17: vehicle.mass_kg: expected a mass above "
            "vehicle.wheel_mass_kg (20 kg, its default)");
}

// A road patch's keys must be ones the tire model in use reads; each refusal names its key.
constexpr const char* kCarPatch = "[vehicle]\ntype = \"car\"\n[[road.patches]]\nx_min_m = 5.0\n";
constexpr const char* kTabulated =
    "[tire]\nmodel = \"tabulated\"\nslip = [0.0, 0.1, 1.0]\nmu = [0.0, 1.0, 0.8]\n";

TEST(SceneLoader, RefusesAPatchTableWithTheBurckhardtTire) {
  const SceneError e = Refused(std::string(kCarPatch) + "slip = [0.0, 0.1]\nmu = [0, -1.0, 0.5]\n");
  EXPECT_EQ(std::string(e.what()),
            "bad.toml:5:8: road.patches[0].slip: expected tire.model = \"tabulated\" for slip/mu "
            "tables");
}

TEST(SceneLoader, RefusesAPatchWithoutASurface) {
  const SceneError e = Refused(kCarPatch);
  EXPECT_EQ(std::string(e.what()),
            "bad.toml:3:1: road.patches[0]: expected a surface: surface = a preset, or c1, c2 and "
            "c3");
}

TEST(SceneLoader, RefusesAPresetInAPatchWithTheTabulatedTireAtThePreset) {
  const SceneError e = Refused(std::string(kTabulated) + kCarPatch + "surface = \"ice\"\n");
  EXPECT_EQ(e.key(), "road.patches[0].surface");
  EXPECT_EQ(e.line(), 9);
}

TEST(SceneLoader, RefusesANanPatchBoundAtThatBound) {
  const SceneError e =
      Refused("[vehicle]\ntype = \"car\"\n[[road.patches]]\nsurface = \"ice\"\ny_min_m = nan\n");
  EXPECT_EQ(
      std::string(e.what()),
      "bad.toml:5:11: road.patches[0].y_min_m: expected a number (±inf for no bound), got nan");
}

TEST(SceneLoader, RefusesASteeringAngleWithoutASteeringType) {
  const SceneError e = Refused("[vehicle]\ntype = \"car\"\n[steering]\nangle_deg = 2.0\n");
  EXPECT_EQ(std::string(e.what()),
            "bad.toml:4:13: steering.angle_deg: expected no angle with steering.type = \"none\" "
            "(set a type: constant, step, ramp or sine)");
}

TEST(SceneLoader, RefusesASineSteeringAtOrAboveTheNyquistFrequencyOfTheControlRate) {
  // The car's 1 kHz control rate: 500 Hz is its Nyquist frequency; 1000 Hz would read 0 always.
  const std::string car =
      "[vehicle]\ntype = \"car\"\n[steering]\ntype = \"sine\"\n"
      "angle_deg = 2.0\nfrequency_hz = ";
  for (const char* f : {"1000.0", "500.0"}) {
    const SceneError e = Refused(car + f + "\n");
    EXPECT_EQ(e.key(), "steering.frequency_hz") << f;
    EXPECT_NE(std::string(e.what()).find("below 500 Hz, the Nyquist frequency"), std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(LoadSceneFromString(car + "499.0\n", "ok.toml"));
}

TEST(SceneLoader, RefusesACarKeyOnTheQuarterCarNamingTheVehicleType) {
  const SceneError e = Refused("[vehicle]\ntrack_width_m = 1.5\n");
  EXPECT_EQ(std::string(e.what()),
            "bad.toml:2:17: vehicle.track_width_m: needs vehicle.type = \"car\"");
}

TEST(SceneLoader, RefusesTheAnalyticCarStepOnTheQuarterCar) {
  const SceneError e = Refused("[sim]\nanalytic_car_step = \"fixed\"\n");
  EXPECT_EQ(std::string(e.what()),
            "bad.toml:2:21: sim.analytic_car_step: needs vehicle.type = \"car\"");
}

TEST(SceneLoader, RefusesAnAnalyticCarStepThatIsNotAScheme) {
  const SceneError e = Refused("[vehicle]\ntype = \"car\"\n[sim]\nanalytic_car_step = \"rk2\"\n");
  EXPECT_EQ(e.key(), "sim.analytic_car_step");
  EXPECT_NE(std::string(e.what()).find("adaptive"), std::string::npos) << e.what();
}

// A --set that breaks a rule stated on another key is refused at the key the user wrote.
SceneError RefusedCarSet(const std::vector<std::string>& sets) {
  const std::string car = BRAKELAB_SOURCE_DIR "/scenes/car_dry_100kmh.toml";
  return testing::RefusalOf([&] { LoadScene(car, sets); }, car);
}

TEST(SceneLoader, BlamesANegativeRearTorqueOnTheRearTorque) {
  const SceneError e =
      RefusedCarSet({"controller.type=\"constant\"", "controller.rear_torque_nm=-5"});
  EXPECT_EQ(e.file(), "--set controller.rear_torque_nm=-5");
  EXPECT_EQ(e.key(), "controller.rear_torque_nm");
  EXPECT_NE(std::string(e.what()).find(">= 0"), std::string::npos) << e.what();
}

TEST(SceneLoader, BlamesATooStiffWheelLoopOnTheMassThatWasSet) {
  const SceneError e = RefusedCarSet({"vehicle.mass_kg=40000"});
  EXPECT_EQ(e.file(), "--set vehicle.mass_kg=40000");
  EXPECT_EQ(e.key(), "vehicle.mass_kg");
  EXPECT_NE(std::string(e.what()).find("keeps sim.physics_step_s valid, which needs a step of "
                                       "at most"),
            std::string::npos)
      << e.what();
}

TEST(SceneLoader, BlamesACgBelowTheWheelCentresOnTheWheelRadiusThatWasSet) {
  const SceneError e = RefusedCarSet({"vehicle.wheel_radius_m=5"});
  EXPECT_EQ(e.file(), "--set vehicle.wheel_radius_m=5");
  EXPECT_EQ(e.key(), "vehicle.wheel_radius_m");
  EXPECT_NE(std::string(e.what()).find("vehicle.cg_height_m"), std::string::npos) << e.what();
}

TEST(SceneLoader, BlamesTooFewWheelSubstepsOnTheSubstepsThatWereSet) {
  const SceneError e = RefusedCarSet({"sim.wheel_substeps=1"});
  EXPECT_EQ(e.file(), "--set sim.wheel_substeps=1");
  EXPECT_EQ(e.key(), "sim.wheel_substeps");
  EXPECT_NE(std::string(e.what()).find("keeps sim.physics_step_s valid"), std::string::npos)
      << e.what();
}

TEST(SceneLoader, SaysANumberBeyondTheDoubleRangeIsOneRatherThanAString) {
  const SceneError e = Refused("", {"vehicle.mass_kg=1e400"});
  EXPECT_EQ(std::string(e.what()),
            "--set vehicle.mass_kg=1e400:1:17: vehicle.mass_kg: expected a finite number, got "
            "1e400: beyond the range of a double (about 1.8e308)");
  // A bare word is still a string: --set road.surface=ice.
  EXPECT_EQ(LoadSceneFromString("", "ok.toml", {"road.surface=ice"}).road.front().preset, "ice");
}

TEST(SceneLoader, BoundsTheInitialSpeedInsteadOfBlamingThePhysicsStep) {
  const SceneError e = Refused("[vehicle]\ninitial_speed_mps = 1e308\n");
  EXPECT_EQ(std::string(e.what()),
            "bad.toml:2:21: vehicle.initial_speed_mps: expected a speed of at most 150 m/s "
            "(scenes/README.md, Bounds), got 1e308");
}

// Gravity, θ and mass of 1e300 would give a stopping distance of −3.8e295.
TEST(SceneLoader, RefusesMagnitudesBeyondThePhysicalBounds) {
  struct Case {
    const char* text;
    const char* key;
    const char* bound;
  };
  const Case cases[] = {
      {"[sim]\ngravity_mps2 = 1e300\n", "sim.gravity_mps2", "a gravity of at most 100 m/s²"},
      {"[tire]\ntheta = 1e300\n", "tire.theta", "a friction scale θ of at most 2"},
      {"[vehicle]\nmass_kg = 1e300\n", "vehicle.mass_kg", "a mass of at most 10000 kg"},
      {"[brake]\nmax_torque_nm = 1e300\n", "brake.max_torque_nm", "a torque of at most 100000 N·m"},
      {"[controller]\ntorque_nm = 2e5\n", "controller.torque_nm", "a torque of at most 100000 N·m"},
      {"[disturbance]\nbrake_torque_amplitude_nm = -1e6\n", "disturbance.brake_torque_amplitude_nm",
       "a torque of at most 100000 N·m"},
  };
  for (const Case& c : cases) {
    const SceneError e = Refused(c.text);
    EXPECT_EQ(e.key(), c.key);
    EXPECT_EQ(e.line(), 2) << c.text;
    EXPECT_EQ(
        e.message().rfind(std::string("expected ") + c.bound + " (scenes/README.md, Bounds)", 0),
        0u)
        << e.what();
  }
}

TEST(SceneLoader, AcceptsValuesAtTheBounds) {
  const Scene s = LoadSceneFromString(
      // On ice, so that θ μmax stays within the tire's peak bound (tire/README.md), and
      // at a step within the wheel loop's stability limit for this load (sim/README.md).
      "[vehicle]\nmass_kg = 1e4\ninitial_speed_mps = 150\n[tire]\ntheta = 2\n[road]\n"
      "surface = \"ice\"\n[sim]\ngravity_mps2 = 100\nphysics_step_s = 2.5e-7\n"
      "control_period_s = 2.5e-7\n[brake]\nmax_torque_nm = 1e5\n",
      "ok.toml");
  EXPECT_EQ(s.vehicle.mass_kg, kMaxMassKg);
  EXPECT_EQ(s.vehicle.initial_speed_mps, kMaxSpeedMps);
  EXPECT_EQ(s.theta, kMaxTheta);
  EXPECT_EQ(s.vehicle.gravity_mps2, kMaxGravityMps2);
  EXPECT_EQ(s.brake.max_torque_nm, kMaxTorqueNm);
}

// A step of 1e-12 s would pass `validate` and then need 3e13 steps.
TEST(SceneLoader, RefusesARunOfMoreStepsThanTheCap) {
  const SceneError e = Refused("[sim]\nphysics_step_s = 1e-12\ncontrol_period_s = 1e-7\n");
  EXPECT_EQ(std::string(e.what()),
            "bad.toml:2:18: sim.physics_step_s: expected at most 1e9 physics steps per run "
            "(sim.max_time_s / sim.physics_step_s = 3e13)");
  // With the step at its default, the time that was set is at fault.
  const SceneError t = Refused("[sim]\nmax_time_s = 1e6\n");
  EXPECT_EQ(std::string(t.what()),
            "bad.toml:2:14: sim.max_time_s: expected at most 1e9 physics steps per run "
            "(sim.physics_step_s = 0.0001 s, its default)");
}

// A scene at or below the stop speed would end "stopped no (max_time_s)" after 0 steps.
TEST(SceneLoader, RefusesASceneThatStartsAtOrBelowItsStopSpeed) {
  const SceneError e = Refused("[vehicle]\ninitial_speed_mps = 0.5\n");
  EXPECT_EQ(std::string(e.what()),
            "bad.toml:2:21: vehicle.initial_speed_mps: expected a speed above sim.stop_speed_mps "
            "(0.5 m/s): the scene starts stopped");
  const SceneError s = Refused("[sim]\nstop_speed_mps = 25\n");  // v0 is the default 20 m/s
  EXPECT_EQ(std::string(s.what()),
            "bad.toml:2:18: sim.stop_speed_mps: expected a stop speed below "
            "vehicle.initial_speed_mps (20 m/s, its default)");
}

// The car's default initial speed is its own (100 km/h), not the quarter car's.
TEST(SceneLoader, QuotesTheCarsOwnDefaultSpeedWhenTheStopSpeedIsAboveIt) {
  const SceneError e = Refused("[vehicle]\ntype = \"car\"\n[sim]\nstop_speed_mps = 30\n");
  EXPECT_EQ(std::string(e.what()),
            "bad.toml:4:18: sim.stop_speed_mps: expected a stop speed below "
            "vehicle.initial_speed_mps (27.7778 m/s, its default)");
}

TEST(SceneLoader, RefusesAStopSpeedBelowItsFloorSoEveryRunEnds) {
  const SceneError e = Refused("[sim]\nstop_speed_mps = 0\n");
  EXPECT_EQ(std::string(e.what()),
            "bad.toml:2:18: sim.stop_speed_mps: expected a finite stop speed of at least 0.01 m/s "
            "(a run must end; scenes/README.md)");
  EXPECT_EQ(LoadSceneFromString("[sim]\nstop_speed_mps = 0.01\n", "ok.toml").run.stop_speed_mps,
            kMinStopSpeedMps);
}

// At the floor the run still ends by stopping: the analytic locked wheel reaches 0.01 m/s, and
// its distance is the sliding closed form (v0² − vs²)/(2 g θ μ(1)) within 1 %.
TEST(SceneLoader, AStopSpeedAtTheFloorEndsTheRunAtTheSlidingDistance) {
  Scene s = LoadScene(BRAKELAB_SOURCE_DIR "/scenes/locked_wheel.toml",
                      {"sim.stop_speed_mps=0.01", "sim.plant=\"analytic\""});
  auto plant = BuildPlant(s);
  auto loop = BuildControlLoop(s);
  const Road road = BuildRoad(s);
  const RunResult r = RunBraking(*plant, *loop, road, s.run);
  EXPECT_TRUE(r.summary.stopped);
  const double mu1 = road.TireAt(0).Mu(1.0);
  const double closed = (20.0 * 20.0 - 0.01 * 0.01) / (2 * 9.8 * mu1);
  EXPECT_NEAR(r.summary.stopping_distance_m, closed, 0.01 * closed);
}

}  // namespace
}  // namespace brakelab
