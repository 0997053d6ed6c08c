// Regtest suite files written for a test: a fresh folder, a suite file in it whose tests run the
// repository's scenes, and the lines that open one test (tests/config/regtest_suite_test.cc,
// tests/app/regtest_test.cc).
#ifndef BRAKELAB_TESTS_SUPPORT_REGTEST_FILES_H_
#define BRAKELAB_TESTS_SUPPORT_REGTEST_FILES_H_

#include <filesystem>
#include <fstream>
#include <string>

namespace brakelab::testing {

// An empty temporary folder of this name (removed first if it is there).
inline std::filesystem::path FreshDir(const std::string& name) {
  const std::filesystem::path d =
      std::filesystem::temp_directory_path() / ("brakelab_regtest_test_" + name);
  std::filesystem::remove_all(d);
  return d;
}

// A suite file in a fresh folder whose scenes are the repository's.
inline std::filesystem::path WriteSuite(const std::string& name, const std::string& body) {
  const std::filesystem::path d = FreshDir(name);
  std::filesystem::create_directories(d);
  const std::filesystem::path p = d / "suite.toml";
  std::ofstream(p) << body;
  return p;
}

// The first three lines of a suite file's test `name` on the repository's scene `scene`; the
// test's own keys follow from line 4.
inline std::string TestOn(const std::string& scene, const std::string& name = "a") {
  return "[[tests]]\nname = \"" + name + "\"\nscene = \"" + BRAKELAB_SOURCE_DIR "/scenes/" + scene +
         "\"\n";
}

}  // namespace brakelab::testing

#endif  // BRAKELAB_TESTS_SUPPORT_REGTEST_FILES_H_
