// A plugin built "against another ABI": the loader must refuse it by name.
extern "C" __attribute__((visibility("default"))) int rgbdflow_plugin_abi_version() { return 999; }
extern "C" __attribute__((visibility("default"))) void rgbdflow_plugin_register(void*) {}
