#pragma once
// Whole-file gzip reading and deterministic gzip writing (zlib is hidden in gzip.cpp).
#include <string>
#include <string_view>

#include "src/core/status.h"

namespace bn {

// True when the bytes start with the gzip magic 1f 8b.
bool LooksGzipped(std::string_view bytes);

// Inflates a whole gzip stream (several concatenated members are allowed, as in `gzip -c a b`).
// `name` is used in error messages only. Truncated data or a bad CRC is a ParseError.
Result<std::string> GunzipBytes(std::string_view gz, const std::string& name);

// Deflates into one gzip member with a fixed header (mtime 0, no file name, OS 3 = Unix) and fixed
// level 6, so the same input always gives the same bytes for a given zlib.
Result<std::string> GzipBytes(std::string_view data);

// Reads a file; gzip data (detected by its magic, not by the extension) is inflated, anything else is
// returned as is. A missing file is NotFound naming the path. A name ending in ".gz" whose content is not
// gzip is a ParseError, so that garbage is reported as such rather than as a JSON error.
Result<std::string> ReadMaybeGzipFile(const std::string& path);

// Reads a file's raw bytes. NotFound when it does not exist.
Result<std::string> ReadFileBytes(const std::string& path);

// Writes bytes atomically (a temporary file in the same folder, then rename), creating parent folders.
Status WriteFileBytes(const std::string& path, std::string_view bytes);

// Writes `data` gzip-compressed when `path` ends in ".gz", plain otherwise.
Status WriteMaybeGzipFile(const std::string& path, std::string_view data);

}  // namespace bn
