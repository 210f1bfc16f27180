// Test fixture: a plugin of the right ABI version whose build differs from
// mnav's (here: the other std::string ABI), as a plugin compiled with
// -D_GLIBCXX_USE_CXX11_ABI=0 would report it. mnav must refuse it, naming
// what differs, before calling its registration.
#include <cstdio>
#include <string>

#include "mnav/core/plugin_loader.hpp"

extern "C" __attribute__((visibility("default"))) unsigned mnav_plugin_abi_version(void) {
  return mnav::kPluginAbiVersion;
}
extern "C" __attribute__((visibility("default"))) void mnav_plugin_build_abi(char* out, std::size_t n) {
  std::string s = mnav::plugin_build_abi_string();
  const auto at = s.find("cxx11_abi=");
  if (at != std::string::npos) s[at + 10] = s[at + 10] == '1' ? '0' : '1';
  std::snprintf(out, n, "%s", s.c_str());
}
extern "C" __attribute__((visibility("default"))) int mnav_plugin_register(void*, char* err, std::size_t n) {
  std::snprintf(err, n, "registration must not be reached");
  return 1;
}
