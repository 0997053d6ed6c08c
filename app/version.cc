#include "brakelab/app/version.h"

#include "brakelab_version_info.h"

namespace brakelab {

std::string BrakelabVersion() {
  return std::string(BRAKELAB_VERSION) + " (commit " + BRAKELAB_GIT_COMMIT + ")";
}

}  // namespace brakelab
