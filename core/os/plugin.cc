#include "core/os/plugin.h"

#include <dlfcn.h>

namespace decal {

void* open_decal_module(const std::string& file, std::string& error) {
  std::string dir;
  Dl_info info;
  if (dladdr(reinterpret_cast<void*>(&open_decal_module), &info) && info.dli_fname) {
    dir = info.dli_fname;
    const auto slash = dir.rfind('/');
    dir = slash == std::string::npos ? std::string() : dir.substr(0, slash + 1);
  }
  void* h = dlopen((dir + file).c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!h) h = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!h) {
    const char* e = dlerror();
    error = "cannot load the module " + file + ": " + (e ? e : "unknown error");
  }
  return h;
}

void* decal_module_symbol(void* handle, const std::string& file, const char* symbol, std::string& error) {
  void* s = handle ? dlsym(handle, symbol) : nullptr;
  if (!s) error = file + " lacks its entry point " + symbol;
  return s;
}

}  // namespace decal
