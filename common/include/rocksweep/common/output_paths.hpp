#pragma once
// The one rule for output paths, in every command: the folder that is to hold a file you name
// must exist (a typo must not create /nonexistent/dir/ as root); a folder you name for output is
// created when its parent exists. Defaults the program picks itself (out/<name>.db) are
// created by their owner. Both throw InputError naming the option and the path.
#include <filesystem>
#include <string>

namespace rocksweep::common {

// The folder of the outputs whose path the program picks itself (a sweep's default store, its
// shards), relative to the working directory; git ignores it in the source tree.
inline const std::filesystem::path kOutputFolder{"out"};

// For an output file: its parent folder (the current one when it has none) must be an existing
// folder, and the path itself must not be a folder.
void requireOutputFile(const std::filesystem::path& file, const std::string& option);

// For an output folder: creates it when missing (its parent must exist); it must not be a file.
void makeOutputDir(const std::filesystem::path& dir, const std::string& option);

}  // namespace rocksweep::common
