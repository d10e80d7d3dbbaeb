// Price table, cost formula, SHA-256, the SQLite response cache and client config parsing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "src/llm/cache.h"
#include "src/llm/client.h"
#include "src/llm/prices.h"
#include "src/llm/sha256.h"
#include "tests/common/error_cases.h"

namespace bn::llm {
namespace {

const std::string kPrices = std::string(BN_SOURCE_DIR) + "/configs/prices.yaml";

std::string TmpPath(const std::string& name) {
  std::filesystem::create_directories(BN_TEST_TMP);
  return std::string(BN_TEST_TMP) + "/" + name + "_" + std::to_string(getpid());
}

TEST(Prices, RepositoryTableHasThePaperModels) {
  auto table = PriceTable::Load(kPrices);
  ASSERT_TRUE(table.ok()) << table.status().ToString();
  auto p = table->Find("gpt-4.1");
  ASSERT_TRUE(p.ok());
  EXPECT_DOUBLE_EQ(p->input_per_mtok, 2.0);
  EXPECT_DOUBLE_EQ(p->cached_input_per_mtok, 0.5);
  EXPECT_DOUBLE_EQ(p->output_per_mtok, 8.0);
  auto mini = table->Find("gpt-4.1-mini");
  ASSERT_TRUE(mini.ok());
  EXPECT_DOUBLE_EQ(mini->input_per_mtok, 0.40);
  EXPECT_DOUBLE_EQ(mini->cached_input_per_mtok, 0.10);
  EXPECT_DOUBLE_EQ(mini->output_per_mtok, 1.60);
  auto nano = table->Find("gpt-4.1-nano");
  ASSERT_TRUE(nano.ok());
  EXPECT_DOUBLE_EQ(nano->cached_input_per_mtok, 0.025);
  auto snapshot = table->Find("gpt-4.1-mini-2025-04-14");
  ASSERT_TRUE(snapshot.ok());
  EXPECT_DOUBLE_EQ(snapshot->input_per_mtok, 0.40);  // the longest matching glob, not gpt-4.1-2025-*
  EXPECT_TRUE(table->Find("gpt-4o").ok());
  auto local = table->Find("batchnav-cooccurrence");
  ASSERT_TRUE(local.ok());
  EXPECT_EQ(local->output_per_mtok, 0.0);
}

TEST(Prices, UnknownModelNamesModelAndFile) {
  auto table = PriceTable::Load(kPrices);
  ASSERT_TRUE(table.ok());
  auto p = table->Find("claude-9");
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.status().code(), StatusCode::kNotFound);
  EXPECT_NE(p.status().message().find("claude-9"), std::string::npos);
  EXPECT_NE(p.status().message().find("prices.yaml"), std::string::npos);
}

TEST(Prices, CostSplitsCachedInput) {
  ModelPrice p{"gpt-4.1", 2.0, 0.5, 8.0};
  Usage u;
  u.prompt_tokens = 1000000;
  u.cached_prompt_tokens = 200000;
  u.completion_tokens = 500000;
  EXPECT_NEAR(CostUsd(p, u), 0.8 * 2.0 + 0.2 * 0.5 + 0.5 * 8.0, 1e-12);
  Usage none;
  EXPECT_EQ(CostUsd(p, none), 0.0);
}

TEST(Prices, CachedInputDefaultsToInput) {
  auto t = PriceTable::Parse("models:\n  m: {input: 1.5, output: 3}\n", "inline.yaml");
  ASSERT_TRUE(t.ok());
  EXPECT_DOUBLE_EQ(t->Find("m")->cached_input_per_mtok, 1.5);
}

// Price tables that must not parse, by what their error names.
const testing::ErrorCase kBadPrices[] = {
    {"RejectsUnknownTopLevelKey", "model:\n  m: {input: 1, output: 2}\n", {"bad.yaml", "'model'"}},
    {"RejectsNegativePrice", "models:\n  m: {input: -1, output: 2}\n", {"line 2", "negative"}},
    {"RejectsMissingOutput", "models:\n  m: {input: 1}\n", {"'m'"}},
    {"RejectsNonNumber", "models:\n  m: {input: cheap, output: 2}\n", {"'input' is not a number"}},
    {"RejectsUnknownField", "models:\n  m: {input: 1, output: 2, batch: 0.5}\n", {"'batch'"}},
};

class PricesBad : public ::testing::TestWithParam<testing::ErrorCase> {};

TEST_P(PricesBad, IsRejected) {
  testing::ExpectErrorHas(PriceTable::Parse(GetParam().input, "bad.yaml"), GetParam().message_has);
}

INSTANTIATE_TEST_SUITE_P(Prices, PricesBad, ::testing::ValuesIn(kBadPrices), testing::CaseName<testing::ErrorCase>);

TEST(Prices, MissingFileIsNotFound) {
  auto t = PriceTable::Load("/nonexistent/prices.yaml");
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.status().code(), StatusCode::kNotFound);
}

TEST(Prices, GlobMatch) {
  EXPECT_TRUE(GlobMatch("gpt-4.1-2025-*", "gpt-4.1-2025-04-14"));
  EXPECT_FALSE(GlobMatch("gpt-4.1-2025-*", "gpt-4.1-mini-2025-04-14"));
  EXPECT_TRUE(GlobMatch("*", ""));
  EXPECT_TRUE(GlobMatch("a*b*c", "aXbYc"));
  EXPECT_FALSE(GlobMatch("a*b*c", "aXbY"));
}

TEST(Sha256, Fips180Vectors) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  Sha256 pieces;  // incremental updates across block boundaries give the same digest
  const std::string msg = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
  for (char c : msg) pieces.Update(std::string_view(&c, 1));
  auto d = pieces.Finish();
  EXPECT_EQ(d[0], 0x24);
  EXPECT_EQ(d[31], 0xc1);
}

TEST(Cache, KeysDependOnEverythingButN) {
  const std::string a = CacheRequestDigest("http://x/v1", "gpt-4.1", "t=1", "[m]");
  EXPECT_NE(a, CacheRequestDigest("http://y/v1", "gpt-4.1", "t=1", "[m]"));
  EXPECT_NE(a, CacheRequestDigest("http://x/v1", "gpt-4o", "t=1", "[m]"));
  EXPECT_NE(a, CacheRequestDigest("http://x/v1", "gpt-4.1", "t=0", "[m]"));
  EXPECT_NE(a, CacheRequestDigest("http://x/v1", "gpt-4.1", "t=1", "[n]"));
  EXPECT_EQ(a, CacheRequestDigest("http://x/v1", "gpt-4.1", "t=1", "[m]"));
  EXPECT_NE(CacheKey(a, 0), CacheKey(a, 1));
  EXPECT_EQ(CacheKey(a, 0).size(), 64u);
}

TEST(Cache, RoundTripInARealSqliteFile) {
  const std::string path = TmpPath("cache_roundtrip.sqlite");
  std::remove(path.c_str());
  {
    auto cache = ResponseCache::Open(path, false);
    ASSERT_TRUE(cache.ok()) << cache.status().ToString();
    CachedSample s{"gpt-4.1", "Reasoning: x\nAnswer: 3", "stop", {}};
    s.usage.prompt_tokens = 120;
    s.usage.completion_tokens = 30;
    s.usage.cached_prompt_tokens = 0;
    s.usage.estimated = true;
    ASSERT_TRUE((*cache)->PutBatch({{"k1", s}, {"k2", s}}).ok());
    auto hit = (*cache)->Get("k1");
    ASSERT_TRUE(hit.ok());
    ASSERT_TRUE(hit->has_value());
    EXPECT_EQ((**hit).content, "Reasoning: x\nAnswer: 3");
    EXPECT_EQ((**hit).usage.prompt_tokens, 120);
    EXPECT_TRUE((**hit).usage.estimated);
    auto miss = (*cache)->Get("nope");
    ASSERT_TRUE(miss.ok());
    EXPECT_FALSE(miss->has_value());
    EXPECT_EQ(*(*cache)->Count(), 2);
  }
  // The file is a real SQLite database: reopen read-only in a new connection.
  auto again = ResponseCache::Open(path, true);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(*(*again)->Count(), 2);
  auto k2 = (*again)->Get("k2");
  ASSERT_TRUE(k2.ok() && k2->has_value());
  EXPECT_EQ((**k2).usage.completion_tokens, 30);
  EXPECT_FALSE((*again)->PutBatch({{"k3", CachedSample{}}}).ok());  // replay-only never writes
}

TEST(Cache, ReplayOfAMissingFileIsNotFound) {
  auto cache = ResponseCache::Open(TmpPath("does_not_exist.sqlite"), true);
  ASSERT_FALSE(cache.ok());
  EXPECT_EQ(cache.status().code(), StatusCode::kNotFound);
}

TEST(Cache, ModeNames) {
  EXPECT_EQ(*ParseCacheMode("off"), CacheMode::kOff);
  EXPECT_EQ(*ParseCacheMode("read-write"), CacheMode::kReadWrite);
  EXPECT_EQ(*ParseCacheMode("replay-only"), CacheMode::kReplayOnly);
  EXPECT_FALSE(ParseCacheMode("replay").ok());
}

TEST(ClientConfig, CacheNeedsAPath) {
  LlmClientConfig c;
  c.cache_mode = CacheMode::kReplayOnly;
  Status s = ValidateLlmClientConfig(c);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("llm.cache_path"), std::string::npos);
}

TEST(ClientConfig, TemperatureOutOfRange) {
  LlmClientConfig c;
  c.temperature = 2.5;
  EXPECT_FALSE(ValidateLlmClientConfig(c).ok());
}

TEST(ClientConfig, BaseUrlNeedsAScheme) {
  LlmClientConfig c;
  c.base_url = "127.0.0.1:8000/v1";
  EXPECT_FALSE(ValidateLlmClientConfig(c).ok());
}

TEST(ClientConfig, ServerKindFromUrl) {
  LlmClientConfig c;
  EXPECT_EQ(ResolveServerKind(c), ServerKind::kOpenAi);
  c.base_url = "http://localhost:11434/v1";
  EXPECT_EQ(ResolveServerKind(c), ServerKind::kOllama);
  c.base_url = "https://myres.openai.azure.com/openai/deployments/gpt4";
  EXPECT_EQ(ResolveServerKind(c), ServerKind::kAzure);
  c.base_url = "http://127.0.0.1:8000/v1";
  EXPECT_EQ(ResolveServerKind(c), ServerKind::kGeneric);
  c.server_kind = ServerKind::kLlamaCpp;
  EXPECT_EQ(ResolveServerKind(c), ServerKind::kLlamaCpp);
}

TEST(ClientConfig, OpenAiNeedsTheKeyVariable) {
  LlmClientConfig c;
  c.api_key_env = "BN_TEST_SURELY_UNSET_KEY_VARIABLE";
  c.prices_path = kPrices;
  auto client = LlmClient::Create(c);
  ASSERT_FALSE(client.ok());
  EXPECT_NE(client.status().message().find("BN_TEST_SURELY_UNSET_KEY_VARIABLE"), std::string::npos);
}

TEST(ClientConfig, UnpricedModelFailsAtCreate) {
  LlmClientConfig c;
  c.base_url = "http://127.0.0.1:9/v1";
  c.model = "mystery-model";
  c.prices_path = kPrices;
  auto client = LlmClient::Create(c);
  ASSERT_FALSE(client.ok());
  EXPECT_NE(client.status().message().find("mystery-model"), std::string::npos);
}

}  // namespace
}  // namespace bn::llm
