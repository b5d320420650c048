/// @file
/// Shared helpers of the libFuzzer harnesses: Talon's loaders take file paths, so each input
/// is written to a file in a folder made once per process (mkdtemp under $TMPDIR, else
/// /dev/shm, else /tmp) and removed when the process exits normally. scripts/fuzz.sh also
/// points TMPDIR at a folder of its own that it removes, for runs that end in a crash.
///
/// The rule of every harness: a talon::InputError (ConfigError included) is the expected
/// answer to bad input and is caught; any other exception escapes (std::terminate -> abort, a
/// finding), as do crashes, sanitizer reports, hangs and the explicit invariant checks below.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

namespace talon::fuzz {

/// Writes @p data to "<process folder>/<name>" (replacing the previous input of that name) and
/// returns the path.
std::string writeInput(const std::uint8_t* data, std::size_t size, const std::string& name);

/// Checksums stop a fuzzer at the door: almost every mutation of a model or dataset is refused
/// as corrupt. When @p message is Talon's "checksum mismatch (stored X, content Y)" (X may be
/// quoted) and X, of the same length as Y, occurs in @p bytes, replaces it by Y there and
/// returns true, so that the caller can load the input again and reach the checks behind it.
/// Callers allow a few rounds: datasets have a file seal and a checksum attribute, and fixing
/// the attribute changes the sealed bytes.
bool fixChecksum(std::string* bytes, const std::string& message);

/// Writes the input to "<process folder>/<name>" and calls @p load with its path; when @p load
/// refuses it with an InputError that fixChecksum can correct (and @p reseal), writes the
/// corrected bytes and calls @p load again, up to @p attempts loads in all. Any other exception
/// escapes (a finding).
void loadResealing(const std::uint8_t* data, std::size_t size, const std::string& name,
                   int attempts, bool reseal, const std::function<void(const std::string&)>& load);

/// The process folder (created on first use).
const std::string& inputFolder();

/// A violated invariant of a loader's result (e.g. a loaded tensor whose values do not match
/// its shape): prints @p what and aborts, so libFuzzer records the input as a crash.
[[noreturn]] void violated(const std::string& what);

/// Aborts through violated() when @p ok is false.
inline void require(bool ok, const char* what) {
  if (!ok) violated(what);
}

}  // namespace talon::fuzz
