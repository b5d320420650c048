/// @file
/// Strict parsing of numbers given on a command line, in a list file or in file metadata: a
/// number is plain decimal ("-1.5", "2e-3"; no hexadecimal, no "inf"/"nan", no trailing
/// characters), finite, and in range; every message names what was being read.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "talon/core/types.h"

namespace talon {

/// True when @p text is a plain decimal number: optional sign, digits with an optional
/// fraction, an optional exponent; surrounding blanks allowed.
bool isDecimalNumber(const std::string& text);
/// True when @p text is a plain decimal integer (optional sign, digits).
bool isDecimalInteger(const std::string& text);

/// One finite decimal number, without blanks around it; throws InputError naming @p what.
double parseReal(const std::string& text, const std::string& what);
/// One finite decimal number in [@p lo, @p hi]; throws InputError naming @p what and the range.
double parseReal(const std::string& text, const std::string& what, double lo, double hi);
/// One decimal integer in [@p lo, @p hi]: digits with at most a minus sign, no blanks; throws
/// InputError naming @p what.
std::int64_t parseInteger(const std::string& text, const std::string& what,
                          std::int64_t lo = INT64_MIN, std::int64_t hi = INT64_MAX);
/// One non-negative decimal integer (seeds): digits only (no sign, no blanks); throws
/// InputError.
std::uint64_t parseUnsigned(const std::string& text, const std::string& what);

/// Parses "a,b,c" into exactly @p count finite numbers; throws InputError naming @p what.
std::vector<double> parseNumbers(const std::string& text, int count, const std::string& what);

/// Parses "x,y,z" into a Vec3; throws InputError naming @p what.
Vec3 parseVec3(const std::string& text, const std::string& what);

/// Parses "a,b,c" into distinct integers in [@p lo, @p hi] (no empty entry); throws InputError
/// naming @p what.
std::vector<int> parseIntegerList(const std::string& text, const std::string& what, int lo, int hi);

/// The non-empty items of "a,b,c".
std::vector<std::string> splitList(const std::string& text);

/// @p arg quoted for a POSIX shell when it holds anything but [A-Za-z0-9-_./,=:+@%].
std::string shellQuoted(const std::string& arg);

}  // namespace talon
