#pragma once
#include <filesystem>
#include <string>

namespace rocksweep::testing {

void writeFile(const std::filesystem::path& path, const std::string& text);
std::string readFile(const std::filesystem::path& path);  // "" when missing

}  // namespace rocksweep::testing
