// SPDX-License-Identifier: MIT
// A fresh directory under the system temp folder for one test, removed with everything in it: the one temp-dir
// helper of the test suites.
#pragma once
#include <catch2/catch.hpp>

#include <stdlib.h>  // mkdtemp

#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <system_error>

namespace fixel::test {

class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "fixel-test-XXXXXX").string();
    REQUIRE(mkdtemp(pattern.data()) != nullptr);
    path = pattern;
  }
  ~TempDir() {
    std::error_code ignored;  // a destructor must not throw; a leftover temp folder is harmless
    std::filesystem::remove_all(path, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  // The path of `name` (which may contain folders) inside the directory; nothing is created.
  std::string file(const std::string& name) const { return path + "/" + name; }

  // Writes `bytes` to `name`, creating the folders on the way; returns its path.
  std::string write(const std::string& name, const std::string& bytes) const {
    std::string p = file(name);
    std::filesystem::create_directories(std::filesystem::path(p).parent_path());
    std::ofstream out(p, std::ios::binary);
    out << bytes;
    REQUIRE(out.good());
    return p;
  }

  // The names of the directory's entries: what a failed write must not have left behind.
  std::set<std::string> names() const {
    std::set<std::string> result;
    for (const auto& entry : std::filesystem::directory_iterator(path)) result.insert(entry.path().filename().string());
    return result;
  }

  std::string path;
};

}  // namespace fixel::test
