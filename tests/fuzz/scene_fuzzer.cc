// libFuzzer target for the scene and sweep loaders (clang, ASan + UBSan; scripts/test runs it
// for 60 s, seeded from scenes/). Property: any input either loads, or is refused with a
// SceneError whose message starts with `file:line:column: `. Anything else (another exception,
// a crash, a leak, UB) is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <regex>
#include <string>
#include <string_view>

#include "brakelab/config/scene_loader.h"
#include "brakelab/config/sweep.h"

namespace {

void CheckRefusal(const brakelab::SceneError& e) {
  static const std::regex kPosition(R"(^[^\n]+:[0-9]+:[0-9]+: )");
  if (!std::regex_search(e.what(), kPosition) || e.line() < 1 || e.column() < 1) {
    std::fprintf(stderr, "refusal without file:line:column: %s\n", e.what());
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    brakelab::LoadSceneFromString(text, "fuzz.toml");
  } catch (const brakelab::SceneError& e) {
    CheckRefusal(e);
  }
  try {
    brakelab::LoadSweepFromString(text, "fuzz.toml", BRAKELAB_SOURCE_DIR "/scenes");
  } catch (const brakelab::SceneError& e) {
    CheckRefusal(e);
  }
  return 0;
}
