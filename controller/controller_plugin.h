/* The C ABI of a brake controller loaded at run time (controller/README.md, "C plug-ins").
 *
 * A plug-in is a shared library that exports one function, brakelab_controller_plugin(), which
 * returns a pointer to a static table of function pointers (MuJoCo's mjpPlugin style: a
 * versioned table, not a C++ class, so a plug-in built by any C compiler loads into any brakelab
 * of the same ABI version). Only C types cross the boundary: doubles, ints, char arrays and an
 * opaque instance pointer. This header is only types; it compiles as C99 and as C++.
 *
 * The host (config/controller_plugin.cc) calls, per wheel and per run:
 *   create once → reset once before the run → compute every control period → destroy.
 * An instance is used by one thread at a time; distinct instances may run in parallel threads,
 * so a plug-in keeps its state in the instance, not in globals.
 */
#ifndef BRAKELAB_CONTROLLER_CONTROLLER_PLUGIN_H_
#define BRAKELAB_CONTROLLER_CONTROLLER_PLUGIN_H_

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Bumped on any change of the structs or the table below. The host refuses a table whose
 * abi_version differs; abi_version is the table's first member so it can always be read. */
#define BRAKELAB_CONTROLLER_ABI_VERSION 1

/* The one symbol the host looks up (dlsym). */
#define BRAKELAB_CONTROLLER_PLUGIN_SYMBOL "brakelab_controller_plugin"

/* The size of the error buffer create() may write a NUL-terminated message into. */
#define BRAKELAB_CONTROLLER_ERROR_SIZE 512

/* What a wheel's sensors report at one control instant (controller/brake_controller.h,
 * BrakeMeasurement). SI units. */
typedef struct brakelab_measurement {
  double t_s;             /* time since brake onset */
  double omega_radps;     /* wheel angular speed */
  double v_mps;           /* vehicle longitudinal speed (reference-speed estimate) */
  double brake_torque_nm; /* the torque the brake actuator delivers now */
  double slip_ref;        /* reference slip λd at t */
  double slip_ref_rate;   /* λd' [1/s] */
  double slip_ref_accel;  /* λd'' [1/s²] */
} brakelab_measurement;

/* What the host tells create() about the loop the instance will run in. The nominal values are
 * the scene's controller model (controller.model_* keys, else the vehicle's; on the car, the
 * wheel's own quarter), the same the built-in pid/bang_bang/absmc receive. */
typedef struct brakelab_controller_context {
  double control_period_s;     /* sim.control_period_s: compute() is called this often */
  int wheel;                   /* 0 for the quarter car; on the car 0 FL, 1 FR, 2 RL, 3 RR */
  double wheel_radius_m;       /* nominal R */
  double slip_speed_floor_mps; /* slip denominator floor: λ = (v − ωR)/max(|v|, floor) */
  double max_torque_nm;        /* brake.max_torque_nm: the actuator saturates here */
  double model_mass_kg;        /* nominal quarter mass */
  double model_wheel_inertia_kgm2;
} brakelab_controller_context;

typedef struct brakelab_controller_plugin_t {
  int abi_version;  /* BRAKELAB_CONTROLLER_ABI_VERSION the plug-in was built with */
  const char* name; /* short name, e.g. "pid_c"; the summary shows "plugin:<name>" */

  /* Makes an instance from [controller.params]: `count` names and values (numbers; the table's
   * order). Returns NULL on refusal, with a NUL-terminated reason written to `error` (at most
   * `error_size` bytes, BRAKELAB_CONTROLLER_ERROR_SIZE), e.g. "kp: expected a number >= 0". */
  void* (*create)(const brakelab_controller_context* context, const char* const* names,
                  const double* values, int count, char* error, size_t error_size);
  /* Back to the initial state; called once before a run. */
  void (*reset)(void* instance);
  /* The commanded brake torque [N·m] for this period (zero-order hold for period_s). */
  double (*compute)(void* instance, const brakelab_measurement* measurement, double period_s);
  /* Optional (NULL: none). Signals of the last compute: sets *names and *values to `count`
   * entries owned by the instance, valid until its next call, and returns count. Names the host
   * knows go into traces: slip, slip_rate, e1, e2, s, f, g, u, theta_hat, delta_hat, d_hat. */
  int (*diagnostics)(void* instance, const char* const** names, const double** values);
  /* Frees an instance create() returned. */
  void (*destroy)(void* instance);
} brakelab_controller_plugin_t;

/* The type of the exported function. A plug-in defines:
 *   const brakelab_controller_plugin_t* brakelab_controller_plugin(void) { return &table; } */
typedef const brakelab_controller_plugin_t* (*brakelab_controller_plugin_fn)(void);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* BRAKELAB_CONTROLLER_CONTROLLER_PLUGIN_H_ */
