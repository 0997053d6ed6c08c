/* A shared library that is not a brakelab plug-in: it lacks brakelab_controller_plugin(). */
int not_a_brakelab_plugin(void) { return 0; }
