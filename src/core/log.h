#pragma once
// Minimal logging to stderr; the hot loop never logs.
#include <string>

namespace bn {

enum class LogLevel { kDebug = 0, kInfo = 1, kWarning = 2, kError = 3 };

void SetLogLevel(LogLevel level);
void Log(LogLevel level, const std::string& message);
inline void LogInfo(const std::string& m) { Log(LogLevel::kInfo, m); }
inline void LogWarning(const std::string& m) { Log(LogLevel::kWarning, m); }
inline void LogError(const std::string& m) { Log(LogLevel::kError, m); }

// The git revision the binary was built from, "-dirty" when tracked files had local edits (stamped at every
// build; recorded in summary.json and run.json).
const char* GitRevision();
// The project version of CMakeLists.txt, e.g. "0.1.0" (recorded in run.json).
const char* BatchnavVersion();
// The current UTC time through strftime: ISO 8601 ("2026-12-21T18:00:00Z") by default, as the manifests record it.
std::string UtcNow(const char* strftime_format = "%Y-%m-%dT%H:%M:%SZ");

}  // namespace bn
