#include "src/llm/cache.h"

#include <sqlite3.h>

#include <chrono>

#include "src/llm/sha256.h"

namespace bn::llm {

Result<CacheMode> ParseCacheMode(std::string_view text) {
  if (text == "off") return CacheMode::kOff;
  if (text == "read-write") return CacheMode::kReadWrite;
  if (text == "replay-only") return CacheMode::kReplayOnly;
  return InvalidArgument("cache mode '" + std::string(text) + "' is not one of off, read-write, replay-only");
}

const char* CacheModeName(CacheMode mode) {
  switch (mode) {
    case CacheMode::kOff: return "off";
    case CacheMode::kReadWrite: return "read-write";
    case CacheMode::kReplayOnly: return "replay-only";
  }
  return "off";
}

std::string CacheRequestDigest(std::string_view endpoint, std::string_view model, std::string_view params,
                               std::string_view canonical_messages) {
  Sha256 sha;
  sha.Update("batchnav-llm-cache-v1\n");
  sha.Update(endpoint);
  sha.Update("\n");
  sha.Update(model);
  sha.Update("\n");
  sha.Update(params);
  sha.Update("\n");
  sha.Update(canonical_messages);
  return sha.FinishHex();
}

std::string CacheKey(std::string_view request_digest, int sample_index) {
  return Sha256Hex(std::string(request_digest) + ":" + std::to_string(sample_index));
}

struct ResponseCache::Impl {
  sqlite3* db = nullptr;
  sqlite3_stmt* get = nullptr;
  sqlite3_stmt* put = nullptr;
  ~Impl() {
    sqlite3_finalize(get);
    sqlite3_finalize(put);
    if (db) sqlite3_close(db);
  }
};

namespace {

constexpr const char* kSchema =
    "CREATE TABLE IF NOT EXISTS responses ("
    " key TEXT PRIMARY KEY,"
    " model TEXT NOT NULL,"
    " content TEXT NOT NULL,"
    " finish_reason TEXT NOT NULL,"
    " prompt_tokens INTEGER NOT NULL,"
    " completion_tokens INTEGER NOT NULL,"
    " cached_tokens INTEGER NOT NULL,"
    " usage_estimated INTEGER NOT NULL,"
    " created_unix REAL NOT NULL)";

Status SqlError(sqlite3* db, const std::string& path, const std::string& what) {
  return IoError(path + ": sqlite " + what + ": " + (db ? sqlite3_errmsg(db) : "out of memory"));
}

}  // namespace

ResponseCache::ResponseCache(std::string path, std::unique_ptr<Impl> impl)
    : path_(std::move(path)), impl_(std::move(impl)) {}
ResponseCache::~ResponseCache() = default;

Result<std::unique_ptr<ResponseCache>> ResponseCache::Open(const std::string& path, bool read_only) {
  auto impl = std::make_unique<Impl>();
  int flags = read_only ? SQLITE_OPEN_READONLY : (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  flags |= SQLITE_OPEN_NOMUTEX;  // one thread (the pump) uses the connection
  if (sqlite3_open_v2(path.c_str(), &impl->db, flags, nullptr) != SQLITE_OK) {
    Status s = read_only ? NotFound(path + ": cannot open the response cache for replay: " +
                                    (impl->db ? sqlite3_errmsg(impl->db) : "?"))
                         : SqlError(impl->db, path, "open");
    return s;
  }
  sqlite3_busy_timeout(impl->db, 5000);
  if (!read_only) {
    // WAL lets a second process read while we write; NORMAL sync is durable enough for a cache.
    sqlite3_exec(impl->db, "PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL;", nullptr, nullptr, nullptr);
    if (sqlite3_exec(impl->db, kSchema, nullptr, nullptr, nullptr) != SQLITE_OK) {
      return SqlError(impl->db, path, "create table");
    }
  }
  if (sqlite3_prepare_v2(impl->db,
                         "SELECT model, content, finish_reason, prompt_tokens, completion_tokens, cached_tokens,"
                         " usage_estimated FROM responses WHERE key = ?1",
                         -1, &impl->get, nullptr) != SQLITE_OK) {
    return SqlError(impl->db, path, "prepare (is this a batchnav response cache?)");
  }
  if (!read_only &&
      sqlite3_prepare_v2(impl->db, "INSERT OR REPLACE INTO responses VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)", -1,
                         &impl->put, nullptr) != SQLITE_OK) {
    return SqlError(impl->db, path, "prepare insert");
  }
  return std::unique_ptr<ResponseCache>(new ResponseCache(path, std::move(impl)));
}

Result<std::optional<CachedSample>> ResponseCache::Get(const std::string& key) {
  sqlite3_stmt* st = impl_->get;
  sqlite3_reset(st);
  sqlite3_bind_text(st, 1, key.data(), static_cast<int>(key.size()), SQLITE_TRANSIENT);
  int rc = sqlite3_step(st);
  if (rc == SQLITE_DONE) return std::optional<CachedSample>();
  if (rc != SQLITE_ROW) return SqlError(impl_->db, path_, "read");
  auto text = [&](int col) {
    const unsigned char* p = sqlite3_column_text(st, col);
    return p ? std::string(reinterpret_cast<const char*>(p), sqlite3_column_bytes(st, col)) : std::string();
  };
  CachedSample s;
  s.model = text(0);
  s.content = text(1);
  s.finish_reason = text(2);
  s.usage.prompt_tokens = sqlite3_column_int64(st, 3);
  s.usage.completion_tokens = sqlite3_column_int64(st, 4);
  s.usage.cached_prompt_tokens = sqlite3_column_int64(st, 5);
  s.usage.estimated = sqlite3_column_int(st, 6) != 0;
  sqlite3_reset(st);
  return std::optional<CachedSample>(std::move(s));
}

Status ResponseCache::PutBatch(const std::vector<std::pair<std::string, CachedSample>>& rows) {
  if (!impl_->put) return InvalidArgument(path_ + ": the response cache was opened read-only");
  if (rows.empty()) return Status::Ok();
  if (sqlite3_exec(impl_->db, "BEGIN", nullptr, nullptr, nullptr) != SQLITE_OK) {
    return SqlError(impl_->db, path_, "begin");
  }
  const double now = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  sqlite3_stmt* st = impl_->put;
  for (const auto& [key, s] : rows) {
    sqlite3_reset(st);
    sqlite3_bind_text(st, 1, key.data(), static_cast<int>(key.size()), SQLITE_TRANSIENT);
    sqlite3_bind_text(st, 2, s.model.data(), static_cast<int>(s.model.size()), SQLITE_TRANSIENT);
    sqlite3_bind_text(st, 3, s.content.data(), static_cast<int>(s.content.size()), SQLITE_TRANSIENT);
    sqlite3_bind_text(st, 4, s.finish_reason.data(), static_cast<int>(s.finish_reason.size()), SQLITE_TRANSIENT);
    sqlite3_bind_int64(st, 5, s.usage.prompt_tokens);
    sqlite3_bind_int64(st, 6, s.usage.completion_tokens);
    sqlite3_bind_int64(st, 7, s.usage.cached_prompt_tokens);
    sqlite3_bind_int(st, 8, s.usage.estimated ? 1 : 0);
    sqlite3_bind_double(st, 9, now);
    if (sqlite3_step(st) != SQLITE_DONE) {
      Status err = SqlError(impl_->db, path_, "insert");
      sqlite3_exec(impl_->db, "ROLLBACK", nullptr, nullptr, nullptr);
      return err;
    }
  }
  sqlite3_reset(st);
  if (sqlite3_exec(impl_->db, "COMMIT", nullptr, nullptr, nullptr) != SQLITE_OK) {
    Status err = SqlError(impl_->db, path_, "commit");
    sqlite3_exec(impl_->db, "ROLLBACK", nullptr, nullptr, nullptr);
    return err;
  }
  return Status::Ok();
}

Result<int64_t> ResponseCache::Count() {
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(impl_->db, "SELECT COUNT(*) FROM responses", -1, &st, nullptr) != SQLITE_OK) {
    return SqlError(impl_->db, path_, "count");
  }
  int64_t n = 0;
  if (sqlite3_step(st) == SQLITE_ROW) n = sqlite3_column_int64(st, 0);
  sqlite3_finalize(st);
  return n;
}

}  // namespace bn::llm
