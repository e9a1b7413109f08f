#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/output_paths.hpp>

namespace rocksweep::common {
namespace {

std::filesystem::path parentOf(const std::filesystem::path& p) {
  const auto parent = p.parent_path();
  return parent.empty() ? std::filesystem::path(".") : parent;
}

void requireFolder(const std::filesystem::path& folder, const std::filesystem::path& for_path, const std::string& option) {
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec))
    throw InputError(option, "the folder '" + folder.string() + "' (for '" + for_path.string() +
                                 "') does not exist; create it first or choose another path");
}

}  // namespace

void requireOutputFile(const std::filesystem::path& file, const std::string& option) {
  requireFolder(parentOf(file), file, option);
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) throw InputError(option, "'" + file.string() + "' is a folder, not a file");
}

void makeOutputDir(const std::filesystem::path& dir, const std::string& option) {
  std::error_code ec;
  if (std::filesystem::is_directory(dir, ec)) return;
  if (std::filesystem::exists(dir, ec)) throw InputError(option, "'" + dir.string() + "' exists and is not a folder");
  requireFolder(parentOf(dir), dir, option);
  if (!std::filesystem::create_directory(dir, ec) && ec)
    throw InputError(option, "cannot create the folder '" + dir.string() + "': " + ec.message());
}

}  // namespace rocksweep::common
