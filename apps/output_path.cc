#include "apps/output_path.h"

#include <filesystem>
#include <system_error>

#include "core/errors.h"

namespace stowsim::apps {

void CreateOutputDirectory(const std::string& path, const std::string& option) {
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  if (dir.empty()) return;
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error || !std::filesystem::is_directory(dir)) {
    ThrowInputError(dir.string(), option, path,
                    "its directory must exist or be creatable" +
                        (error ? " (" + error.message() + ")" : std::string(" (not a directory)")));
  }
}

}  // namespace stowsim::apps
