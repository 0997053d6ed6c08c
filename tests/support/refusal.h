// The refusal tests of the scene, sweep and suite readers: the SceneError a load throws, caught so
// that a test can compare its position, key and message.
#ifndef BRAKELAB_TESTS_SUPPORT_REFUSAL_H_
#define BRAKELAB_TESTS_SUPPORT_REFUSAL_H_

#include <gtest/gtest.h>

#include <string>

#include "brakelab/config/scene_loader.h"

namespace brakelab::testing {

// The SceneError `load()` throws; a test failure showing `input` if it throws none.
template <typename Load>
SceneError RefusalOf(const Load& load, const std::string& input) {
  try {
    load();
  } catch (const SceneError& e) {
    return e;
  }
  ADD_FAILURE() << "accepted:\n" << input;
  return SceneError("", 0, 0, "", "");
}

}  // namespace brakelab::testing

#endif  // BRAKELAB_TESTS_SUPPORT_REFUSAL_H_
