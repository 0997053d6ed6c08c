/* A plug-in whose compute() raises SIGSEGV when [controller.params] crash != 0, else holds a
 * constant torque_nm: a sweep must record the crashed run and finish the others. */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "brakelab/controller/controller_plugin.h"

typedef struct crash {
  int crash;
  double torque_nm;
} crash;

static void* crash_create(const brakelab_controller_context* c, const char* const* names,
                          const double* values, int count, char* error, size_t error_size) {
  crash* p = (crash*)malloc(sizeof *p);
  int i;
  (void)c;
  if (!p) return NULL;
  p->crash = 0;
  p->torque_nm = 500.0;
  for (i = 0; i < count; ++i) {
    if (strcmp(names[i], "crash") == 0) {
      p->crash = values[i] != 0.0;
    } else if (strcmp(names[i], "torque_nm") == 0) {
      p->torque_nm = values[i];
    } else {
      snprintf(error, error_size, "unknown parameter '%s'", names[i]);
      free(p);
      return NULL;
    }
  }
  return p;
}

static void crash_reset(void* instance) { (void)instance; }

static double crash_compute(void* instance, const brakelab_measurement* m, double period_s) {
  const crash* p = (const crash*)instance;
  (void)m;
  (void)period_s;
  if (p->crash) raise(SIGSEGV);
  return p->torque_nm;
}

static void crash_destroy(void* instance) { free(instance); }

static const brakelab_controller_plugin_t kPlugin = {BRAKELAB_CONTROLLER_ABI_VERSION,
                                                     "crash",
                                                     crash_create,
                                                     crash_reset,
                                                     crash_compute,
                                                     NULL,
                                                     crash_destroy};

const brakelab_controller_plugin_t* brakelab_controller_plugin(void) { return &kPlugin; }
