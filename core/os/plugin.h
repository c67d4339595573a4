// Loading decal's own shared modules at run time (dlopen), so that the libraries only one
// sub-command needs (OpenCV's image codecs with GDAL; mrcal with CHOLMOD, FreeImage, ...)
// are not loaded, relocated and initialised by every process: a start-up cost a production
// line would pay once per camera (measured in docs/results.md, "Speed").
#pragma once
#include <string>

namespace decal {

// dlopen of `file` (e.g. "libdecal_imageio.so") from the directory of libdecal_core.so (the
// build tree keeps them together), else wherever the dynamic loader finds it. Returns the
// handle, or nullptr with `error` set to one line naming the file.
void* open_decal_module(const std::string& file, std::string& error);

// dlsym of `symbol` in `handle`; nullptr with `error` set when absent.
void* decal_module_symbol(void* handle, const std::string& file, const char* symbol, std::string& error);

}  // namespace decal
