/* A plug-in built with another ABI version: the host must refuse it before calling anything. */
#include <stddef.h>

#include "brakelab/controller/controller_plugin.h"

static const brakelab_controller_plugin_t kPlugin = {
    BRAKELAB_CONTROLLER_ABI_VERSION + 1, "wrong_abi", NULL, NULL, NULL, NULL, NULL};

const brakelab_controller_plugin_t* brakelab_controller_plugin(void) { return &kPlugin; }
