// The Bullet car's body against the linear pitch-plane and roll-plane closed forms of
// vehicle/body_modes.h (docs/design.md §9, "Body pitch and roll: closed forms and the Bullet
// car"): a braking step and a steering step, each measured for its frequency, damping, overshoot
// and steady value. Both step schemes, as in bullet_car_test.cc.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "brakelab/plugin/bullet_car.h"
#include "brakelab/tests/support/braking_fixture.h"
#include "brakelab/tests/support/car_schemes.h"
#include "brakelab/tests/support/step_features.h"
#include "brakelab/tests/support/user_world.h"
#include "brakelab/vehicle/body_modes.h"

namespace brakelab {
namespace {

using testing::Features;
using testing::StepFeatures;

using testing::kCoarse;
using testing::kFine;
using testing::Scheme;

constexpr int kCarSolverIterations = 6;  // the car's (plugin/README.md, "Solver iterations")

struct CarWorld {
  testing::UserWorld w;
  Scheme scheme;
  std::unique_ptr<BulletCar> car;
  CarWorld(const Scheme& s, const CarDef& def) : w(def.gravity_mps2), scheme(s) {
    w.world.getSolverInfo().m_numIterations = kCarSolverIterations;
    BulletCarOptions opt;
    opt.wheel_substeps = s.substeps;
    car = BulletCar::Attach(w.world, def, testing::PresetRoad(), opt);
  }
  void Step() { w.world.stepSimulation(scheme.step_s, 1, scheme.step_s); }
};

// One sample every millisecond, whatever the scheme.
constexpr double kSampleS = 1e-3;
struct Sample {
  double t = 0.0, angle = 0.0, vx = 0.0;
  double lateral_n = 0.0;  // Σ tire force along the car's left, road plane
  double body_ay = 0.0;    // the chassis CG's acceleration along the car's left [m/s²]
  double gyro_nm = 0.0;    // Σ J ω r: the spinning wheels' roll moment on the body
};

// Runs `seconds`, recording pitch (roll = false) or roll.
std::vector<Sample> Record(CarWorld& cw, double seconds, bool roll) {
  std::vector<Sample> out;
  const long per_sample = std::lround(kSampleS / cw.scheme.step_s);
  const long n = std::lround(seconds / kSampleS);
  btVector3 v_prev = cw.car->chassis().getLinearVelocity();
  for (long k = 0; k < n; ++k) {
    for (long i = 0; i < per_sample; ++i) cw.Step();
    const CarState s = cw.car->State();
    Sample x;
    x.t = s.t_s;
    x.angle = roll ? s.roll_rad : s.pitch_rad;
    x.vx = s.vx_mps;
    const double left_x = -std::sin(s.yaw_rad), left_y = std::cos(s.yaw_rad);
    const btVector3 v = cw.car->chassis().getLinearVelocity();
    x.body_ay = ((v.x() - v_prev.x()) * left_x + (v.y() - v_prev.y()) * left_y) / kSampleS;
    v_prev = v;
    for (const CarWheelState& w : s.wheels) {
      // The wheel's heading is δ from the car's: its lateral force along the car's left.
      x.lateral_n += w.fy_n * std::cos(w.steer_rad) - w.fx_n * std::sin(w.steer_rad);
      x.gyro_nm += cw.car->def().wheel_inertia_kgm2 * w.omega_radps * s.yaw_rate_radps;
    }
    out.push_back(x);
  }
  return out;
}

double Mean(const std::vector<Sample>& tr, double Sample::*field, double t0, double t1) {
  double s = 0.0;
  int n = 0;
  for (const Sample& x : tr) {
    if (x.t >= t0 && x.t <= t1) {
      s += x.*field;
      ++n;
    }
  }
  return s / n;
}

// The braking step: equal constant torques, 400 N·m per wheel, from t = 0. No wheel locks (slips
// 0.012 front, 0.026 rear), so the deceleration is a step d = 4 Tb/(R (m + 4 J/R²)) = 4.04 m/s²
// within the time the tire force takes to build through the slip, J v/(C_κ R²) ≈ 5 ms, against a
// pitch period of 0.73 s.
constexpr double kBrakeTorqueNm = 400.0;
struct PitchRun {
  BodyModes modes;
  double decel_mps2 = 0.0;
  StepFeatures bullet, closed_form;
};
PitchRun RunBrakingStep(const Scheme& scheme) {
  const CarDef def;
  CarWorld cw(scheme, def);
  PitchRun r;
  r.modes = ComputeBodyModes(def);
  for (int i = 0; i < kCarWheels; ++i) cw.car->SetBrakeTorque(i, kBrakeTorqueNm);
  const std::vector<Sample> tr = Record(cw, 3.0, /*roll=*/false);
  // d from the speed between 0.5 s and 2.5 s (the speed is linear in t after the first ms).
  r.decel_mps2 = (Mean(tr, &Sample::vx, 0.45, 0.55) - Mean(tr, &Sample::vx, 2.45, 2.55)) / 2.0;
  std::vector<double> t, x, cx;
  for (const Sample& s : tr) {
    t.push_back(s.t);
    x.push_back(s.angle);
    cx.push_back(PitchStepResponseRad(r.modes, r.decel_mps2, s.t));
  }
  // Steady: the mean over 2-3 s, where what is left of the step's oscillation is < 0.5 % of it.
  r.bullet = Features(t, x, Mean(tr, &Sample::angle, 2.0, 3.0));
  r.closed_form = Features(t, cx, r.decel_mps2 * r.modes.pitch_per_decel_radpmps2);
  return r;
}

class BulletCarBody : public ::testing::TestWithParam<Scheme> {};

TEST_P(BulletCarBody, SettlesAtTheClosedFormPitchPerUnitDecelerationAfterABrakingStep) {
  const PitchRun r = RunBrakingStep(GetParam());
  ASSERT_GT(r.decel_mps2, 3.5);
  // θ_ss = d (m h + 4J/R)/(k_e L² − m_s g (h_s − R)) = 0.02081 rad at d = 4.048 (2.89° per g);
  // measured 0.02070 (−0.5 %) in both schemes. The 1.5 % allows the settled geometry the linear
  // form leaves out (the pitched car's CG 5 mm forward and its hubs ±7 mm off R, each ≤ 0.3 %);
  // the closed form would miss by 7 % with the arm m_s h_s and by 12 % without the tire spring
  // in k_e.
  EXPECT_NEAR(r.bullet.steady, r.closed_form.steady, 0.015 * r.closed_form.steady);
}

TEST_P(BulletCarBody, PitchesAtTheHeavePitchModesFrequencyAfterABrakingStep) {
  const PitchRun r = RunBrakingStep(GetParam());
  // The heave (1.43 Hz) and pitch (1.47 Hz) modes nearly coincide, so their coupling makes two
  // modes, 1.36 and 1.54 Hz, both in θ. Their sum peaks at 0.360 s and reads, between peak and
  // trough, a damped 1.374 Hz, so f_n = f_d/√(1 − ζ²) = 1.444 Hz with its decrement's ζ. Measured:
  // 0.363 s, and f_n = 1.446 Hz (fine) / 1.450 Hz (coarse), +0.1 / +0.4 %. 2 % holds the 1 ms
  // sampling of peak and trough (0.6 %), the ζ read (0.3 %) and the massless-wheel corner (the hop
  // mode, ~(ω/ω_hop)² = 1 %); 10 % more pitch inertia would read −4.8 %, the corner without the
  // series tire +3.4 %.
  const auto natural = [](const StepFeatures& f) {
    return f.damped_frequency_hz / std::sqrt(1.0 - f.damping_ratio * f.damping_ratio);
  };
  EXPECT_NEAR(natural(r.bullet), natural(r.closed_form), 0.02 * natural(r.closed_form));
  EXPECT_NEAR(r.bullet.peak_t, r.closed_form.peak_t, 0.03 * r.closed_form.peak_t);
}

TEST_P(BulletCarBody, OvershootsAndDecaysAsTheHeavePitchModesDamping) {
  const PitchRun r = RunBrakingStep(GetParam());
  // Closed form: each mode's ζ from the corner's damping at its frequency, c (k_t/(k + k_t))²
  // to first order: ζ = 0.277 and 0.310, which give a 37.2 % overshoot and a half-cycle
  // decrement that reads ζ = 0.309. Measured 34.7 % and 0.320. The 0.03 / 0.04 allow the
  // massless-wheel corner (the hop mode dissipates a little the closed form does not see); with
  // the damper's c not reduced by the series tire the closed form would read ζ = 0.386 and 27.7 %.
  EXPECT_NEAR(r.bullet.damping_ratio, r.closed_form.damping_ratio, 0.03);
  EXPECT_NEAR(r.bullet.overshoot, r.closed_form.overshoot, 0.04);
}

// The steering step: δ = 0.05 rad from t = 0 at 10 m/s, no brake. At 10 m/s the tires build the
// lateral force within ~0.03 s (m v/(C_f + C_r)), so the roll sees nearly a step of a_y ≈ 1.9
// m/s² (0.2 g: small-angle roll, 2°); the speed falls by 0.3 % over the run (cornering drag).
struct RollRun {
  CarDef def;
  BodyModes modes;
  std::vector<Sample> trace;
};
RollRun RunSteerStep(const Scheme& scheme) {
  RollRun r;
  r.def.initial_speed_mps = 10.0;
  CarWorld cw(scheme, r.def);
  r.modes = ComputeBodyModes(r.def);
  cw.car->SetSteering(0.05);
  r.trace = Record(cw, 2.5, /*roll=*/true);
  return r;
}

TEST_P(BulletCarBody, SettlesAtTheClosedFormRollPerUnitLateralAccelerationAfterASteerStep) {
  const RollRun r = RunSteerStep(GetParam());
  const double ay = Mean(r.trace, &Sample::lateral_n, 1.5, 2.5) / r.def.mass_kg;
  ASSERT_GT(ay, 1.5);
  // φ_ss = (m h + 4J/R) a_y/(k_e t² − m_s g (h_s − R)) = 10.5° per g, less the jacking of
  // body_modes.h point 7 (−0.7 % at 0.2 g): 0.035761 rad at a_y = 1.929 m/s². Measured 0.035707
  // (−0.15 %) in both schemes. 2 % allows the residual oscillation in the 1.5-2.5 s window
  // (< 0.3 %) and the small-angle geometry; the closed form would miss by more without the pillar
  // tilt term (6.2 %), the wheels' gyroscopic moment (3.0 %) or the series tire (13 %).
  const double expected = SteadyRollRad(r.def, r.modes, ay, true);
  EXPECT_NEAR(Mean(r.trace, &Sample::angle, 1.5, 2.5), expected, 0.02 * expected);
}

// The body's roll equation, driven by the moment the body is given: the joint rows carry the
// sprung CG's lateral force m_s a_s to the body at the hubs, h_s − R below its CG, the tires'
// overturning couple R ΣFy reaches it through the camber rows, and the wheels' gyroscopic moment
// Σ J ω r through the same rows (body_modes.h points 2 and 6). Each corner is body_modes.h's
// massless-wheel corner, (k ∥ c) in series with k_t, written in roll: ψ is the roll of the hub
// line (the tires' deflection difference over t), φ − ψ the suspension's:
//   I φ'' = u − k_t t² ψ + G φ,   c (φ' − ψ') = k_t ψ − k (φ − ψ),   I = I_xx + 4 J/2.
// Integrated (RK4, the input linear between samples) from rest over [0, t_end], with k and c
// scaled by the given factors.
std::vector<double> DrivenRoll(const RollRun& r, double k_scale, double c_scale, double t_end) {
  const double inertia = r.def.roll_inertia_kgm2 + 2.0 * r.def.wheel_inertia_kgm2;
  const double arm = r.modes.sprung_cg_height_m - r.def.wheel_radius_m;
  const double t2 = r.def.track_width_m * r.def.track_width_m;
  const double k = k_scale * r.def.suspension_stiffness_npm;
  const double c = c_scale * r.def.suspension_damping_nspm, kt = r.def.tire_vertical_stiffness_npm;
  const double g = r.modes.pillar_tilt_stiffness_nmprad;
  auto input = [&](const Sample& s) {
    return r.modes.sprung_mass_kg * arm * s.body_ay + r.def.wheel_radius_m * s.lateral_n +
           s.gyro_nm;
  };
  struct X {
    double phi, rate, psi;
  };
  auto deriv = [&](const X& x, double u) {
    const double psi_rate = x.rate - (kt * x.psi - k * (x.phi - x.psi)) / c;
    return X{x.rate, (u - kt * t2 * x.psi + g * x.phi) / inertia, psi_rate};
  };
  auto add = [](const X& x, const X& d, double h) {
    return X{x.phi + h * d.phi, x.rate + h * d.rate, x.psi + h * d.psi};
  };
  std::vector<double> out;
  X x{0.0, 0.0, 0.0};
  double u_prev = 0.0;
  const double h = kSampleS;
  for (const Sample& s : r.trace) {
    if (s.t > t_end) break;
    const double u1 = input(s), um = 0.5 * (u_prev + u1);
    const X d1 = deriv(x, u_prev), d2 = deriv(add(x, d1, 0.5 * h), um);
    const X d3 = deriv(add(x, d2, 0.5 * h), um), d4 = deriv(add(x, d3, h), u1);
    x.phi += h / 6.0 * (d1.phi + 2.0 * d2.phi + 2.0 * d3.phi + d4.phi);
    x.rate += h / 6.0 * (d1.rate + 2.0 * d2.rate + 2.0 * d3.rate + d4.rate);
    x.psi += h / 6.0 * (d1.psi + 2.0 * d2.psi + 2.0 * d3.psi + d4.psi);
    u_prev = u1;
    out.push_back(x.phi);
  }
  return out;
}

TEST_P(BulletCarBody, RollsAtTheSprungBodysFrequencyAndDampingUnderTheMomentItIsGiven) {
  const RollRun r = RunSteerStep(GetParam());
  // Least squares over the first 1.2 s (the transient: peak at 0.26 s, trough at 0.61 s) for the
  // stiffness and damping of the driven equation above, as factors on the car's k and c; the
  // fitted body mode is then body_modes.h's for a car with those k and c.
  constexpr double kEnd = 1.2;
  double best = 1e300, best_k = 0.0, best_c = 0.0;
  for (double ks = 0.8; ks <= 1.2001; ks += 0.005) {
    for (double cs = 0.6; cs <= 1.4001; cs += 0.01) {
      const std::vector<double> x = DrivenRoll(r, ks, cs, kEnd);
      double e = 0.0;
      for (size_t i = 0; i < x.size(); ++i) {
        e += (x[i] - r.trace[i].angle) * (x[i] - r.trace[i].angle);
      }
      if (e < best) {
        best = e;
        best_k = ks;
        best_c = cs;
      }
    }
  }
  CarDef fitted = r.def;
  fitted.suspension_stiffness_npm *= best_k;
  fitted.suspension_damping_nspm *= best_c;
  const SecondOrderMode fit = ComputeBodyModes(fitted).roll;
  // Closed form (the corners at the mode's frequency): 2.166 Hz, ζ = 0.432. Fitted: k × 1.010,
  // c × 0.98 (fine) / 0.99 (coarse), so 2.170 / 2.173 Hz and ζ = 0.422 / 0.426, and the fit's RMS
  // residual is 1.1 % of the steady roll. 3 % and 0.03 hold the grid (0.5 % in k, 1 % in c), the
  // massless-wheel corner and the one-sample lag of the measured input (ζ ± ω h/2 = 0.007). A
  // body rolling about its hubs (1.88 Hz) or with c not reduced by the tire (ζ 0.53) fails.
  const double rms = std::sqrt(best / std::round(kEnd / kSampleS));
  EXPECT_LT(rms, 0.03 * Mean(r.trace, &Sample::angle, 1.5, 2.5));
  EXPECT_NEAR(fit.natural_frequency_hz, r.modes.roll.natural_frequency_hz,
              0.03 * r.modes.roll.natural_frequency_hz);
  EXPECT_NEAR(fit.damping_ratio, r.modes.roll.damping_ratio, 0.03);
}

// The first wheel to leave the road in a tightening turn, in closed form (body_modes.h point 8):
// the inner rear, when the rear axle's half of the lateral transfer moment moves its inner
// wheel's whole load, half of m g a/L − (m h + 4J/R) d/L (what the deceleration d leaves it):
//   (m h + 4J/R) a_y + G φ(a_y) = t (m g a − (m h + 4J/R) d)/L,
// with φ the settled roll with jacking (SteadyRollRad) and G φ the roll's CG shift.
double InnerRearLiftLateralMps2(const CarDef& d, const BodyModes& m, double decel_mps2) {
  const double rear_axle_n = (d.mass_kg * d.gravity_mps2 * d.cg_to_front_axle_m -
                              m.pitch_moment_per_decel_kgm * decel_mps2) /
                             d.wheelbase_m;
  double ay = d.gravity_mps2;
  for (int i = 0; i < 50; ++i) {
    const double shift = m.pillar_tilt_stiffness_nmprad * SteadyRollRad(d, m, ay, true);
    ay = (d.track_width_m * rear_axle_n - shift) / m.roll_moment_per_lateral_kgm;
  }
  return ay;
}

TEST_P(BulletCarBody, LiftsItsInnerRearWheelAtTheSettledThresholdInATighteningTurn) {
  // 20 m/s, δ ramped at 0.02 rad/s from 0, no brake: slow against the roll (0.46 s period) and the
  // yaw, so the roll is settled. The inner rear lifts first: the same corners front and rear give
  // each axle half the transfer, and the rear carries less (2405 against 2958 N).
  CarDef def;
  def.initial_speed_mps = 20.0;
  CarWorld cw(GetParam(), def);
  const BodyModes m = ComputeBodyModes(def);
  const long per = std::lround(kSampleS / cw.scheme.step_s);
  double ay = 0.0, decel = 0.0, vx_prev = def.initial_speed_mps;
  bool lifted = false;
  for (int k = 0; k < 6000 && !lifted; ++k) {
    cw.car->SetSteering(0.02 * k * kSampleS);
    for (long i = 0; i < per; ++i) cw.Step();
    const CarState s = cw.car->State();
    ASSERT_GT(s.wheels[kFrontLeft].fz_n, 0.0);  // the rear goes first
    double lateral = 0.0;
    for (const CarWheelState& w : s.wheels) {
      lateral += w.fy_n * std::cos(w.steer_rad) - w.fx_n * std::sin(w.steer_rad);
    }
    ay = lateral / def.mass_kg;
    decel = (vx_prev - s.vx_mps) / kSampleS;  // the cornering drag: ~0.5 m/s² at the end
    vx_prev = s.vx_mps;
    lifted = s.wheels[kRearLeft].fz_n == 0.0;
  }
  ASSERT_TRUE(lifted);
  // Closed form 9.411 m/s² at the measured d = 0.587 m/s²; measured 9.385 (fine) / 9.393
  // (coarse), −0.3 / −0.2 %. 2 % holds the small-angle geometry at 8.6° of roll and the body's
  // lift by the jacking; the closed form would miss by +6.2 % for a rigid body (no CG shift), by
  // +3.2 % without the deceleration's share. The whole car's SSF t/(2h) is 1.21: this wheel
  // lifts at 0.96 g, below the dry tire's 1.17.
  const double expected = InnerRearLiftLateralMps2(def, m, decel);
  EXPECT_NEAR(ay, expected, 0.02 * expected);
}

INSTANTIATE_TEST_SUITE_P(Schemes, BulletCarBody, ::testing::Values(kFine, kCoarse),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace brakelab
