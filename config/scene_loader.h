// Scene loader: TOML file + `--set section.key=value` overrides → validated Scene.
// Every refusal is a SceneError whose message starts with `file:line:column: key:`.
#ifndef BRAKELAB_CONFIG_SCENE_LOADER_H_
#define BRAKELAB_CONFIG_SCENE_LOADER_H_

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "brakelab/config/scene.h"

namespace brakelab {

class SceneError : public std::runtime_error {
 public:
  SceneError(std::string file, int line, int column, std::string key, const std::string& message);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  int column() const { return column_; }
  const std::string& key() const { return key_; }
  // What was expected, without the position and key prefix.
  const std::string& message() const { return message_; }

 private:
  std::string file_;
  int line_, column_;
  std::string key_;
  std::string message_;
};

// Parses, applies overrides in order, checks every key, value type and range, and builds each
// object once (ValidateScene). Throws SceneError on the first problem.
Scene LoadScene(const std::string& path, const std::vector<std::string>& overrides = {});

// Same, from TOML text; `source_name` is used in messages in place of a path.
Scene LoadSceneFromString(std::string_view toml_text, const std::string& source_name,
                          const std::vector<std::string>& overrides = {});

// Scene and sweep files are read only if they are regular files of at most this size.
inline constexpr std::uintmax_t kMaxSceneFileBytes = 16u << 20;

// Reads a scene or sweep file (regular file, size-capped); throws SceneError.
std::string ReadSceneFile(const std::string& path);

// Levenshtein distance, for "did you mean" suggestions.
size_t EditDistance(std::string_view a, std::string_view b);

}  // namespace brakelab

#endif  // BRAKELAB_CONFIG_SCENE_LOADER_H_
