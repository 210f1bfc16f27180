// Test fixture: a plugin that reports an ABI version mnav does not have.
#include <cstddef>
extern "C" __attribute__((visibility("default"))) unsigned mnav_plugin_abi_version(void) { return 999; }
extern "C" __attribute__((visibility("default"))) int mnav_plugin_register(void*, char*, std::size_t) { return 0; }
