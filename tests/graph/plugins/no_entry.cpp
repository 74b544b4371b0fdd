// A shared object without rgbdflow entry points.
extern "C" __attribute__((visibility("default"))) int not_a_plugin() { return 1; }
