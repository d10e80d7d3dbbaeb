#pragma once
// SQLite response cache: one row per *sample*, so a cached run replays the same whether the server
// answered n samples in one request or n separate requests.
//
// Key = SHA-256 hex of "batchnav-llm-cache-v1\n" + endpoint + "\n" + model + "\n" + params + "\n" +
// canonical messages JSON, re-hashed with ":" + sample index (see CacheKeys). `params` holds the
// temperature, max_tokens and base seed as the client sends them; n is NOT part of the key.
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "src/core/status.h"
#include "src/llm/chat.h"

namespace bn::llm {

enum class CacheMode {
  kOff,         // no cache file
  kReadWrite,   // hits are replayed (cost 0), misses are fetched and stored
  kReplayOnly,  // hits are replayed, a miss is a kReplayMiss error; nothing is written
};
Result<CacheMode> ParseCacheMode(std::string_view text);  // off | read-write | replay-only
const char* CacheModeName(CacheMode mode);

struct CachedSample {
  std::string model;
  std::string content;
  std::string finish_reason;
  Usage usage;  // this sample's share of the original request's usage
};

// The digest of everything but the sample index; CacheKey(digest, i) is the row key of sample i.
std::string CacheRequestDigest(std::string_view endpoint, std::string_view model, std::string_view params,
                               std::string_view canonical_messages);
std::string CacheKey(std::string_view request_digest, int sample_index);

class ResponseCache {
 public:
  // read_only opens an existing file (replay-only); otherwise the file and table are created.
  static Result<std::unique_ptr<ResponseCache>> Open(const std::string& path, bool read_only);
  ~ResponseCache();
  ResponseCache(const ResponseCache&) = delete;
  ResponseCache& operator=(const ResponseCache&) = delete;

  Result<std::optional<CachedSample>> Get(const std::string& key);
  // Inserts (or replaces) all rows in one transaction.
  Status PutBatch(const std::vector<std::pair<std::string, CachedSample>>& rows);
  Result<int64_t> Count();
  const std::string& path() const { return path_; }

 private:
  struct Impl;
  ResponseCache(std::string path, std::unique_ptr<Impl> impl);
  std::string path_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bn::llm
