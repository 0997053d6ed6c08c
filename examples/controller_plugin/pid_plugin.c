/* A PID on wheel slip as a brakelab C plug-in (examples/controller_plugin/README.md).
 *
 * The same law as the built-in `pid` (controller/baselines.h, controller/README.md "Baselines"):
 *   λ  = (v − ωR) / max(|v|, v_floor)                       (paper eq. 3, regularised)
 *   x2 = backward difference of λ, low-passed with τ = slip_rate_filter_s (exact discretisation)
 *   e  = λd − λ,   Tb = clamp(kp e + I − kd x2, 0, Tmax),   I += ki e Ts unless saturated in the
 *   direction e pushes, then I is clamped to [−Tmax, 2 Tmax].
 * Written in the same operation order, so with the same gains its runs match the built-in's bit
 * for bit (tests/config/controller_plugin_test.cc). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "brakelab/controller/controller_plugin.h"

typedef struct pid {
  double kp, ki, kd, tau_s;
  double radius_m, floor_mps, max_torque_nm;
  int primed;
  double last_slip, rate, integral;
  double diag[2];
} pid;

static const char* const kDiagNames[2] = {"slip", "slip_rate"};

static double clamp(double x, double lo, double hi) { return x < lo ? lo : hi < x ? hi : x; }

static void* pid_create(const brakelab_controller_context* c, const char* const* names,
                        const double* values, int count, char* error, size_t error_size) {
  pid p = {8000.0, 2.0e5, 0.0, 0.005, 0, 0, 0, 0, 0, 0, 0, {0, 0}};
  int i;
  for (i = 0; i < count; ++i) {
    double* field = strcmp(names[i], "kp") == 0                   ? &p.kp
                    : strcmp(names[i], "ki") == 0                 ? &p.ki
                    : strcmp(names[i], "kd") == 0                 ? &p.kd
                    : strcmp(names[i], "slip_rate_filter_s") == 0 ? &p.tau_s
                                                                  : NULL;
    if (!field) {
      snprintf(error, error_size, "unknown parameter '%s' (kp, ki, kd, slip_rate_filter_s)",
               names[i]);
      return NULL;
    }
    if (!(values[i] >= 0.0) || !isfinite(values[i])) {
      snprintf(error, error_size, "%s: expected a finite number >= 0, got %g", names[i], values[i]);
      return NULL;
    }
    *field = values[i];
  }
  p.radius_m = c->wheel_radius_m;
  p.floor_mps = c->slip_speed_floor_mps;
  p.max_torque_nm = c->max_torque_nm;
  {
    pid* out = (pid*)malloc(sizeof *out);
    if (!out) {
      snprintf(error, error_size, "out of memory");
      return NULL;
    }
    *out = p;
    return out;
  }
}

static void pid_reset(void* instance) {
  pid* p = (pid*)instance;
  p->primed = 0;
  p->rate = 0.0;
  p->integral = 0.0;
  p->diag[0] = p->diag[1] = 0.0;
}

static double pid_compute(void* instance, const brakelab_measurement* m, double ts) {
  pid* p = (pid*)instance;
  const double denom = fmax(fabs(m->v_mps), p->floor_mps);
  const double slip = (m->v_mps - m->omega_radps * p->radius_m) / denom;
  double x2, e, unsat, out;
  int high, low;
  if (!p->primed) { /* the first sample has no difference: rate 0 */
    p->primed = 1;
    p->last_slip = slip;
    p->rate = 0.0;
  } else {
    const double raw = (slip - p->last_slip) / ts;
    p->last_slip = slip;
    p->rate = p->tau_s > 0.0 ? raw + (p->rate - raw) * exp(-ts / p->tau_s) : raw;
  }
  x2 = p->rate;
  e = m->slip_ref - slip;
  unsat = p->kp * e + p->integral - p->kd * x2;
  out = clamp(unsat, 0.0, p->max_torque_nm);
  /* Anti-windup: integrate unless saturated and the error pushes further into saturation. */
  high = unsat >= p->max_torque_nm && e > 0.0;
  low = unsat <= 0.0 && e < 0.0;
  if (!high && !low) p->integral += p->ki * e * ts;
  p->integral = clamp(p->integral, -p->max_torque_nm, 2.0 * p->max_torque_nm);
  p->diag[0] = slip;
  p->diag[1] = x2;
  return out;
}

static int pid_diagnostics(void* instance, const char* const** names, const double** values) {
  pid* p = (pid*)instance;
  *names = kDiagNames;
  *values = p->diag;
  return 2;
}

static void pid_destroy(void* instance) { free(instance); }

static const brakelab_controller_plugin_t kPlugin = {
    BRAKELAB_CONTROLLER_ABI_VERSION,
    "pid_c",
    pid_create,
    pid_reset,
    pid_compute,
    pid_diagnostics,
    pid_destroy,
};

const brakelab_controller_plugin_t* brakelab_controller_plugin(void) { return &kPlugin; }
