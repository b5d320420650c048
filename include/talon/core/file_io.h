/// @file
/// File helpers: atomic writes (a crash or a kill never leaves a half-written result), output
/// checks made before the work starts, and the fault hook the interruption tests use.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace talon {

/// Writes @p content to @p path atomically: to a unique temporary file next to it first, then
/// renamed over @p path. An existing @p path that is not a regular file (a symlink, a FIFO, a
/// device, a directory) is refused, never replaced. Throws InputError naming the path.
void writeFileAtomic(const std::string& path, const std::string& content);

/// For writers that make the file themselves (HDF5, plots): a new unique temporary file name
/// next to @p path (the file is created empty), after the same checks as writeFileAtomic; with
/// @p keep_extension it ends in @p path's extension ("a.tmp.XXXXXX.png").
std::string temporaryFileFor(const std::string& path, bool keep_extension = false);
/// Renames the finished @p temporary over @p path (the atomic step); removes @p temporary and
/// throws InputError if it cannot.
void commitTemporaryFile(const std::string& temporary, const std::string& path);

/// Checks, before any work, that @p path can be written by writeFileAtomic: it is absent or a
/// writable regular file, and its directory exists and is writable. With @p create_directory
/// the directory is created first. Throws InputError naming the path and the reason.
void checkWritable(const std::string& path, bool create_directory = false);

/// Removes the folders checkWritable(..., true) created in this process that are still empty,
/// deepest first: a command that refuses its input after making its output folder leaves
/// nothing behind. The program calls it when a command fails.
void removeEmptyCreatedFolders();

/// A file a call reads or writes, with the name the user gave it ("--out", "trajectory").
struct NamedPath {
  std::string name;
  std::string path;
};

/// The one rule for the files of one call (every command, the batch list and the Python module
/// check through it): throws InputError when one of @p outputs is the same file as one of
/// @p inputs (after resolving links, hard links included) or as another output. Empty paths
/// are ignored.
void refuseOverlappingFiles(const std::vector<NamedPath>& outputs,
                            const std::vector<NamedPath>& inputs);

/// The outputs of one call, written all or none: each goes to a temporary beside its path,
/// commit() renames them all at the end; an error before commit() (a full disk on the second
/// file) leaves none of them, and the destructor removes the temporaries.
class StagedOutputs {
 public:
  StagedOutputs() = default;
  StagedOutputs(const StagedOutputs&) = delete;
  StagedOutputs& operator=(const StagedOutputs&) = delete;
  ~StagedOutputs();
  /// Stages @p content for @p path and returns the temporary that holds it; throws InputError
  /// when it cannot be written.
  std::string write(const std::string& path, const std::string& content);
  /// A temporary (with @p path's extension) for a writer that fills it itself, committed to
  /// @p path with the others.
  std::string temporary(const std::string& path);
  /// Renames every staged file over its path, the first staged last (so it exists only when
  /// every other does, even if the process is killed between renames); an empty one (its
  /// writer failed) is an error.
  void commit();

 private:
  std::vector<std::pair<std::string, std::string>> staged_;  // (temporary, path)
};

/// writeFileAtomic after creating the file's directory (checkWritable with create_directory).
void writeOutput(const std::string& path, const std::string& content);

/// Reads a whole file; throws InputError naming the path if it cannot be read (missing, a
/// directory, unreadable).
std::string readFile(const std::string& path);

/// Test hook: when the environment variable TALON_KILL_AT_WRITE is N > 0, the process kills
/// itself with SIGKILL at its N-th atomic write, after the temporary file is written and
/// before it is renamed (the worst moment). Called by every atomic write.
void atomicWriteFaultPoint();

}  // namespace talon
