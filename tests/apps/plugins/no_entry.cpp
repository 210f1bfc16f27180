// Test fixture: a shared library that is not an mnav plugin (no entry points).
extern "C" __attribute__((visibility("default"))) int some_other_library_function(void) { return 42; }
