/// @file
/// A unique temporary folder per test (mkdtemp under $TMPDIR, else /tmp), removed with its
/// content when the object goes out of scope: tests never write to fixed paths, so parallel
/// ctest runs and concurrent checkouts cannot collide.
#pragma once

#include <string>

namespace talon::test {

class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  /// The folder.
  const std::string& path() const { return path_; }
  /// path() + "/" + @p name.
  std::string file(const std::string& name) const { return path_ + "/" + name; }
  /// Writes @p content to file(@p name) and returns its path.
  std::string write(const std::string& name, const std::string& content) const;
  /// The bytes of file(@p name) ("" if absent).
  std::string read(const std::string& name) const;

 private:
  std::string path_;
};

}  // namespace talon::test
