/* A plug-in that misbehaves from t >= at_s on: it returns `value` (any double, NaN and ±inf
 * included: TOML writes them nan, inf, -inf) instead of torque_nm, or, with `action` set, ends
 * the process inside compute(): 1 raises SIGSEGV, 2 calls abort(), 3 calls exit(0). */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "brakelab/controller/controller_plugin.h"

typedef struct misbehave {
  double torque_nm, value, at_s;
  int action;
  int has_value;
} misbehave;

static void* misbehave_create(const brakelab_controller_context* c, const char* const* names,
                              const double* values, int count, char* error, size_t error_size) {
  misbehave* p = (misbehave*)malloc(sizeof *p);
  int i;
  (void)c;
  if (!p) return NULL;
  p->torque_nm = 500.0;
  p->value = 0.0;
  p->at_s = 0.0;
  p->action = 0;
  p->has_value = 0;
  for (i = 0; i < count; ++i) {
    if (strcmp(names[i], "torque_nm") == 0) {
      p->torque_nm = values[i];
    } else if (strcmp(names[i], "value") == 0) {
      p->value = values[i];
      p->has_value = 1;
    } else if (strcmp(names[i], "at_s") == 0) {
      p->at_s = values[i];
    } else if (strcmp(names[i], "action") == 0) {
      p->action = (int)values[i];
    } else {
      snprintf(error, error_size, "unknown parameter '%s'", names[i]);
      free(p);
      return NULL;
    }
  }
  return p;
}

static void misbehave_reset(void* instance) { (void)instance; }

static double misbehave_compute(void* instance, const brakelab_measurement* m, double period_s) {
  const misbehave* p = (const misbehave*)instance;
  (void)period_s;
  if (m->t_s < p->at_s) return p->torque_nm;
  if (p->action == 1) raise(SIGSEGV);
  if (p->action == 2) abort();
  if (p->action == 3) exit(0);
  return p->has_value ? p->value : p->torque_nm;
}

static void misbehave_destroy(void* instance) { free(instance); }

static const brakelab_controller_plugin_t kPlugin = {BRAKELAB_CONTROLLER_ABI_VERSION,
                                                     "misbehave",
                                                     misbehave_create,
                                                     misbehave_reset,
                                                     misbehave_compute,
                                                     NULL,
                                                     misbehave_destroy};

const brakelab_controller_plugin_t* brakelab_controller_plugin(void) { return &kPlugin; }
