// The CarPlant seam: the full vehicle one physics step at a time, with each wheel's brake torque
// capacity and the front road-wheel angle held over the step, and each wheel's drive torque held
// until it is set again (docs/design.md §9, "Driving and steady state"). Implemented by
// DoubleTrackPlant (the analytic reference, vehicle/double_track_plant.h) and BulletCarPlant
// (plugin/).
#ifndef BRAKELAB_VEHICLE_CAR_PLANT_H_
#define BRAKELAB_VEHICLE_CAR_PLANT_H_

#include <array>
#include <memory>
#include <string>

#include "brakelab/vehicle/car_state.h"

namespace brakelab {

class CarPlant {
 public:
  virtual ~CarPlant() = default;
  virtual void Advance(const std::array<double, kCarWheels>& brake_torque_nm, double steer_rad) = 0;
  // The torque [N·m, > 0 spins the wheel forward] the drive shaft puts on each wheel from the
  // next Advance on, its reaction on the body; 0 (an undriven wheel) until set.
  virtual void SetDriveTorque(const std::array<double, kCarWheels>& drive_torque_nm) = 0;
  virtual CarState State() const = 0;
  virtual CarLedger Ledger() const = 0;
  virtual double step_s() const = 0;
  virtual std::string Name() const = 0;  // "analytic" or "bullet"
};

// A plant stepped `substeps` times per Advance with the inputs held: the analytic reference at
// the car's wheel substep (sim.wheel_substeps), seen by the run loop at the world step.
class SubsteppedCarPlant final : public CarPlant {
 public:
  SubsteppedCarPlant(std::unique_ptr<CarPlant> inner, int substeps)
      : inner_(std::move(inner)), substeps_(substeps) {}
  void Advance(const std::array<double, kCarWheels>& brake_torque_nm, double steer_rad) override {
    for (int i = 0; i < substeps_; ++i) inner_->Advance(brake_torque_nm, steer_rad);
  }
  void SetDriveTorque(const std::array<double, kCarWheels>& drive_torque_nm) override {
    inner_->SetDriveTorque(drive_torque_nm);
  }
  CarState State() const override { return inner_->State(); }
  CarLedger Ledger() const override { return inner_->Ledger(); }
  double step_s() const override { return inner_->step_s() * substeps_; }
  std::string Name() const override { return inner_->Name(); }

 private:
  std::unique_ptr<CarPlant> inner_;
  int substeps_;
};

}  // namespace brakelab

#endif  // BRAKELAB_VEHICLE_CAR_PLANT_H_
