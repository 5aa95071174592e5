// A fresh, empty directory for the running test. ctest runs every test in its own process, in
// parallel, so no two tests may write to the same path: one fixture's shared directory raced
// in CI (one test's SetUp removed it while another was creating files in it).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

namespace holonav::testing {

// Returns <build>/test-tmp/<Suite>.<Test>[/<sub>], emptied and created. Parameterized test
// names' '/' become '_'. Outside a test (no current test info) the directory is "global".
inline std::string FreshTestDir(const std::string& sub = "") {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "global";
  std::replace(name.begin(), name.end(), '/', '_');
  std::string dir = std::string(HOLONAV_BINARY_DIR) + "/test-tmp/" + name;
  if (!sub.empty()) dir += "/" + sub;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// The running test's directory, emptied on its first use in each test and kept afterwards (for
// helpers that make several files in one test).
inline const std::string& TestDir() {
  static std::string dir, owner;
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string test =
      info ? std::string(info->test_suite_name()) + "." + info->name() : "global";
  if (owner != test) {
    dir = FreshTestDir();
    owner = test;
  }
  return dir;
}

}  // namespace holonav::testing
