// Writes output files so that no partial file is ever visible under the final name:
// the content goes to "PATH.tmp.<pid>" in the same directory, is flushed, then renamed.
#pragma once
#include <string>

namespace decal {

// Throws InputError naming `path` when the file cannot be written.
void write_file_atomic(const std::string& path, const std::string& content);

}  // namespace decal
