// The client against the real local server, started in-process on 127.0.0.1 with an ephemeral port.
// Every test bounds its request count and time.
#include <curl/curl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <ostream>
#include <sstream>
#include <thread>

#include "src/core/log.h"
#include "src/llm/client.h"
#include "src/llm/prompts.h"
#include "src/llm/server.h"
#include "tests/common/error_cases.h"

namespace bn::llm {
namespace {

using Clock = std::chrono::steady_clock;

const std::string kPrices = std::string(BN_SOURCE_DIR) + "/configs/prices.yaml";
const std::vector<std::vector<std::string>> kClusters = {
    {"sofa", "tv", "speaker"}, {"desk", "chair", "computer"}, {"sink", "microwave", "refrigerator"}};

double MsSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

std::string TmpPath(const std::string& name) {
  std::filesystem::create_directories(BN_TEST_TMP);
  return std::string(BN_TEST_TMP) + "/" + name + "_" + std::to_string(getpid());
}

LlmServerOptions ServerOptions() {
  LlmServerOptions o;
  o.cooccurrence_path = std::string(BN_SOURCE_DIR) + "/configs/cooccurrence.yaml";
  o.threads = 48;
  o.hang_max_ms = 3000;
  return o;
}

std::unique_ptr<LlmServer> StartServer(const LlmServerOptions& o = ServerOptions()) {
  auto s = LlmServer::Start(o);
  EXPECT_TRUE(s.ok()) << s.status().ToString();
  return s.ok() ? std::move(*s) : nullptr;
}

LlmClientConfig ClientConfig(const LlmServer& server) {
  LlmClientConfig c;
  c.base_url = server.base_url();
  c.model = "batchnav-cooccurrence";
  c.api_key_env = "";
  c.prices_path = kPrices;
  c.timeout_ms = 5000;
  c.max_retries = 3;
  c.backoff_base_ms = 10;
  c.backoff_max_ms = 50;
  return c;
}

std::unique_ptr<LlmClient> MakeClient(const LlmClientConfig& c) {
  auto client = LlmClient::Create(c);
  EXPECT_TRUE(client.ok()) << client.status().ToString();
  return client.ok() ? std::move(*client) : nullptr;
}

ChatRequest ShfRequest(VotePolarity polarity = VotePolarity::kPositive, int n = 1, double temperature = 0) {
  ChatRequest r;
  r.messages = ShfMessages(kClusters, "knife", polarity);
  r.n = n;
  r.temperature = temperature;
  return r;
}

ChatResponse RunOne(LlmClient& client, ChatRequest request, double timeout_ms = 10000) {
  const RequestId id = client.Submit(std::move(request));
  EXPECT_TRUE(client.Wait(id, timeout_ms)) << "request did not finish in time";
  auto r = client.TakeResult(id);
  EXPECT_TRUE(r.has_value());
  return r ? *r : ChatResponse{};
}

// A server and a client of it: the setup most tests share.
class ClientServer : public ::testing::Test {
 protected:
  // Starts the server with `o`, then a client with ClientConfig(server) as `tweak` changes it; false (with a
  // failure) when either does not start.
  bool Start(const LlmServerOptions& o = ServerOptions(),
             const std::function<void(LlmClientConfig&)>& tweak = nullptr) {
    server_ = StartServer(o);
    if (!server_) return false;
    LlmClientConfig c = ClientConfig(*server_);
    if (tweak) tweak(c);
    client_ = MakeClient(c);
    return client_ != nullptr;
  }

  // ClientConfig(server_) reading and writing a fresh SQLite response cache at TmpPath(name).
  LlmClientConfig CachingClientConfig(const std::string& name) const {
    LlmClientConfig c = ClientConfig(*server_);
    c.cache_mode = CacheMode::kReadWrite;
    c.cache_path = TmpPath(name);
    std::remove(c.cache_path.c_str());
    return c;
  }

  std::unique_ptr<LlmServer> server_;
  std::unique_ptr<LlmClient> client_;
};

TEST_F(ClientServer, Success) {
  ASSERT_TRUE(Start());
  ChatRequest req = ShfRequest();
  req.tag = "shf_pos";
  ChatResponse r = RunOne(*client_, req);
  ASSERT_TRUE(r.ok()) << r.error;
  ASSERT_EQ(r.choices.size(), 1u);
  EXPECT_EQ(ParseShfAnswer(r.choices[0].content), std::vector<int>({3})) << r.choices[0].content;
  EXPECT_EQ(r.tag, "shf_pos");
  EXPECT_EQ(r.http_status, 200);
  EXPECT_EQ(r.http_requests, 1);
  EXPECT_EQ(r.retries, 0);
  EXPECT_GT(r.usage.prompt_tokens, 300);
  EXPECT_GT(r.usage.completion_tokens, 10);
  EXPECT_FALSE(r.usage.estimated);
  EXPECT_EQ(r.cost_usd, 0.0);  // a local model
  EXPECT_FALSE(r.cached);
  EXPECT_FALSE(client_->TakeResult(1).has_value());  // taken once
  EXPECT_EQ(client_->Outstanding(), 0);
}

TEST_F(ClientServer, WaitAnyBlocksUntilAReplyThenReturnsFalseWhenIdle) {
  LlmServerOptions o = ServerOptions();
  o.latency_ms = 150;
  ASSERT_TRUE(Start(o));
  EXPECT_FALSE(client_->WaitAny(10));  // nothing outstanding: returns at once
  const RequestId a = client_->Submit(ShfRequest());
  const RequestId b = client_->Submit(ShfRequest(VotePolarity::kNegative));
  int finished = 0;
  while (finished < 2) {
    ASSERT_TRUE(client_->WaitAny(10000)) << "no reply within 10 s";
    finished = static_cast<int>(client_->IsDone(a)) + static_cast<int>(client_->IsDone(b));
    EXPECT_GE(finished, 1);
  }
  EXPECT_EQ(client_->Outstanding(), 0);
  EXPECT_FALSE(client_->WaitAny(10));
  EXPECT_TRUE(client_->TakeResult(a)->ok());
  EXPECT_TRUE(client_->TakeResult(b)->ok());
}

void UseGpt41(LlmClientConfig& c) { c.model = "gpt-4.1"; }

TEST_F(ClientServer, CostFollowsThePriceTable) {
  ASSERT_TRUE(Start(ServerOptions(), UseGpt41));
  ChatResponse r = RunOne(*client_, ShfRequest());
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.model, "gpt-4.1");
  const double expected = (r.usage.prompt_tokens * 2.0 + r.usage.completion_tokens * 8.0) * 1e-6;
  EXPECT_NEAR(r.cost_usd, expected, 1e-12);
  EXPECT_GT(r.cost_usd, 0.0);
  EXPECT_NEAR(client_->Stats().cost_usd, expected, 1e-12);
}

TEST_F(ClientServer, ServerFlagFaultsHitTheFirstRequests) {
  LlmServerOptions o = ServerOptions();
  o.faults = {"500", "429"};
  o.retry_after_s = 0;  // no header: the client's own backoff applies
  ASSERT_TRUE(Start(o));
  ChatResponse r = RunOne(*client_, ShfRequest());
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.retries, 2);
  EXPECT_EQ(server_->stats().faults, 2);
}

// One request with the local server's fault headers, and what the client must make of it. A count is checked only
// where a case gives one (not kAny); `more` holds a case's own checks.
constexpr int kAny = -1;

struct FaultRun {
  const ChatResponse& r;
  double wall_ms;
  const LlmClient& client;
};

struct ClientLimits {
  int max_retries;  // ClientConfig's: 3
  int timeout_ms;   // ClientConfig's: 5000
};

struct FaultCounts {
  int http_status;
  int http_requests;
  int retries;
  int64_t server_requests;  // the server's chat_requests
};

struct FaultCase {
  std::string name;
  std::vector<std::pair<std::string, std::string>> headers;
  ClientLimits client;
  ChatStatus status;
  FaultCounts counts;
  std::function<void(const FaultRun&)> more;
};

void PrintTo(const FaultCase& c, std::ostream* os) { *os << c.name; }

const FaultCase kFaultCases[] = {
    // ClientConfig's backoff would be only ~10 ms.
    {"RateLimitThenSuccessHonoursRetryAfter",
     {{"X-Batchnav-Fault", "429"}, {"X-Batchnav-Retry-After", "1"}},
     {3, 5000},
     ChatStatus::kOk,
     {kAny, 2, 1, kAny},
     [](const FaultRun& run) {
       EXPECT_GE(run.r.retry_wait_ms, 1000.0);
       EXPECT_GE(run.wall_ms, 1000.0);
       EXPECT_LT(run.wall_ms, 4000.0);
     }},
    {"RetryAfterMsTakesPrecedence",
     {{"X-Batchnav-Fault", "429,503"}, {"X-Batchnav-Retry-After", "5"}, {"X-Batchnav-Retry-After-Ms", "300"}},
     {3, 5000},
     ChatStatus::kOk,
     {kAny, kAny, 2, kAny},
     [](const FaultRun& run) {
       EXPECT_GE(run.r.retry_wait_ms, 600.0);
       EXPECT_LT(run.wall_ms, 3000.0);  // not the 2 x 5 s of retry-after
     }},
    {"ServerErrorThenSuccess",
     {{"X-Batchnav-Fault", "500"}},
     {3, 5000},
     ChatStatus::kOk,
     {kAny, kAny, 1, kAny},
     [](const FaultRun& run) { EXPECT_EQ(ParseShfAnswer(run.r.choices.at(0).content), std::vector<int>({3})); }},
    {"MalformedBodyFailsAfterRetries",
     {{"X-Batchnav-Fault", "malformed*"}},
     {2, 5000},
     ChatStatus::kMalformedResponse,
     {kAny, 3, 2, kAny},
     [](const FaultRun& run) {
       EXPECT_TRUE(run.r.choices.empty());
       EXPECT_NE(run.r.error.find("after 2 retries"), std::string::npos) << run.r.error;
       EXPECT_EQ(run.client.Stats().failed, 1);
     }},
    {"TimeoutFailsAfterRetries",
     {{"X-Batchnav-Fault", "hang*"}},
     {1, 300},
     ChatStatus::kTimeout,
     {kAny, 2, kAny, kAny},
     [](const FaultRun& run) {
       EXPECT_GE(run.wall_ms, 600.0);
       EXPECT_LT(run.wall_ms, 2500.0);
     }},
    {"InsufficientQuotaIsNotRetried",
     {{"X-Batchnav-Fault", "quota*"}},
     {3, 5000},
     ChatStatus::kQuotaExceeded,
     {429, 1, 0, 1},
     nullptr},
    {"ShouldRetryFalseIsObeyed",
     {{"X-Batchnav-Fault", "noretry*"}},
     {3, 5000},
     ChatStatus::kServerError,
     {500, 1, kAny, kAny},
     nullptr},
    {"BadRequestIsNotRetried",
     {{"X-Batchnav-Fault", "400*"}},
     {3, 5000},
     ChatStatus::kHttpError,
     {kAny, 1, kAny, kAny},
     nullptr},
    {"RateLimitExhaustsRetries",
     {{"X-Batchnav-Fault", "429*"}, {"X-Batchnav-Retry-After", "0"}},
     {2, 5000},
     ChatStatus::kRateLimited,
     {kAny, kAny, 2, 3},
     nullptr},
};

class ClientServerFault : public ClientServer, public ::testing::WithParamInterface<FaultCase> {};

TEST_P(ClientServerFault, Request) {
  const FaultCase& c = GetParam();
  ASSERT_TRUE(Start(ServerOptions(), [&c](LlmClientConfig& config) {
    config.max_retries = c.client.max_retries;
    config.timeout_ms = c.client.timeout_ms;
  }));
  ChatRequest req = ShfRequest();
  req.headers = c.headers;
  const auto t0 = Clock::now();
  const ChatResponse r = RunOne(*client_, req);
  const double wall = MsSince(t0);
  if (c.status == ChatStatus::kOk) {
    ASSERT_TRUE(r.ok()) << r.error;
  } else {
    EXPECT_EQ(r.status, c.status) << r.error;
  }
  if (c.counts.http_status != kAny) {
    EXPECT_EQ(r.http_status, c.counts.http_status);
  }
  if (c.counts.http_requests != kAny) {
    EXPECT_EQ(r.http_requests, c.counts.http_requests);
  }
  if (c.counts.retries != kAny) {
    EXPECT_EQ(r.retries, c.counts.retries);
  }
  if (c.counts.server_requests != kAny) {
    EXPECT_EQ(server_->stats().chat_requests, c.counts.server_requests);
  }
  if (c.more) c.more(FaultRun{r, wall, *client_});
}

INSTANTIATE_TEST_SUITE_P(ClientServer, ClientServerFault, ::testing::ValuesIn(kFaultCases),
                         testing::CaseName<FaultCase>);

TEST_F(ClientServer, ConnectionRefused) {
  // A port that was just free: bind an ephemeral port, then close it.
  LlmClientConfig c;
  {
    auto s = StartServer();
    ASSERT_TRUE(s);
    c = ClientConfig(*s);
  }
  c.timeout_ms = LlmClientConfig{}.timeout_ms;  // the client's default, as this test always had
  c.max_retries = 1;
  c.backoff_max_ms = 10;
  auto client = MakeClient(c);
  ChatResponse r = RunOne(*client, ShfRequest());
  EXPECT_EQ(r.status, ChatStatus::kConnectionError) << r.error;
  EXPECT_EQ(r.http_requests, 2);
}

TEST_F(ClientServer, MissingUsageIsEstimated) {
  ASSERT_TRUE(Start());
  ChatRequest req = ShfRequest();
  req.headers = {{"X-Batchnav-Usage", "none"}};
  ChatResponse r = RunOne(*client_, req);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_TRUE(r.usage.estimated);
  EXPECT_EQ(r.usage.prompt_tokens, EstimatePromptTokens(req.messages));
  EXPECT_EQ(r.usage.completion_tokens, EstimateCompletionTokens(r.choices.at(0).content));
}

TEST_F(ClientServer, EmulatedPromptCacheIsBilledAtTheCachedRate) {
  LlmServerOptions o = ServerOptions();
  o.prompt_cache_min_tokens = 128;  // the SHF system prompt is shorter than OpenAI's 1024
  ASSERT_TRUE(Start(o, UseGpt41));
  ChatResponse first = RunOne(*client_, ShfRequest());
  ChatResponse second = RunOne(*client_, ShfRequest(VotePolarity::kPositive, 1, 0.5));
  ASSERT_TRUE(first.ok() && second.ok());
  EXPECT_EQ(first.usage.cached_prompt_tokens, 0);
  EXPECT_GT(second.usage.cached_prompt_tokens, 0);
  EXPECT_EQ(second.usage.cached_prompt_tokens % 128, 0);
  const double expected = ((second.usage.prompt_tokens - second.usage.cached_prompt_tokens) * 2.0 +
                           second.usage.cached_prompt_tokens * 0.5 + second.usage.completion_tokens * 8.0) *
                          1e-6;
  EXPECT_NEAR(second.cost_usd, expected, 1e-12);
}

TEST_F(ClientServer, CacheMissHitAndReplay) {
  server_ = StartServer();
  ASSERT_TRUE(server_);
  LlmClientConfig c = CachingClientConfig("llm_cache.sqlite");
  const std::string path = c.cache_path;
  c.model = "gpt-4.1";
  c.seed = 5;
  ChatResponse miss, hit;
  {
    auto client = MakeClient(c);
    miss = RunOne(*client, ShfRequest(VotePolarity::kPositive, 3, 1.0));
    ASSERT_TRUE(miss.ok()) << miss.error;
    EXPECT_FALSE(miss.cached);
    EXPECT_GT(miss.cost_usd, 0.0);
    EXPECT_EQ(server_->stats().chat_requests, 1);
    hit = RunOne(*client, ShfRequest(VotePolarity::kPositive, 3, 1.0));
    ASSERT_TRUE(hit.ok()) << hit.error;
    EXPECT_TRUE(hit.cached);
    EXPECT_EQ(hit.cached_samples, 3);
    EXPECT_EQ(hit.cost_usd, 0.0);
    EXPECT_EQ(hit.http_requests, 0);
    EXPECT_EQ(hit.usage.prompt_tokens, miss.usage.prompt_tokens);  // the original usage, for reference
    EXPECT_EQ(hit.usage.completion_tokens, miss.usage.completion_tokens);
    EXPECT_EQ(hit.billed_usage.prompt_tokens, 0);
    EXPECT_EQ(server_->stats().chat_requests, 1);
    for (size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(hit.choices[i].content, miss.choices[i].content);
      EXPECT_TRUE(hit.choices[i].from_cache);
    }
    // Asking for more samples than are cached fetches only the missing one.
    ChatResponse more = RunOne(*client, ShfRequest(VotePolarity::kPositive, 4, 1.0));
    ASSERT_TRUE(more.ok());
    EXPECT_EQ(more.cached_samples, 3);
    EXPECT_EQ(more.http_requests, 1);
    EXPECT_EQ(server_->stats().chat_requests, 2);
  }
  {
    auto db = ResponseCache::Open(path, true);  // a real SQLite file with one row per sample
    ASSERT_TRUE(db.ok());
    EXPECT_EQ(*(*db)->Count(), 4);
  }
  LlmClientConfig replay = c;
  replay.cache_mode = CacheMode::kReplayOnly;
  auto client = MakeClient(replay);
  ChatResponse again = RunOne(*client, ShfRequest(VotePolarity::kPositive, 3, 1.0));
  ASSERT_TRUE(again.ok()) << again.error;
  EXPECT_TRUE(again.cached);
  EXPECT_EQ(again.choices.at(2).content, miss.choices.at(2).content);
  ChatRequest other = ShfRequest(VotePolarity::kNegative, 3, 1.0);
  other.tag = "shf_neg";
  ChatResponse absent = RunOne(*client, other);
  EXPECT_EQ(absent.status, ChatStatus::kReplayMiss);
  EXPECT_NE(absent.error.find("shf_neg"), std::string::npos);
  EXPECT_NE(absent.error.find(path), std::string::npos);
  EXPECT_EQ(absent.http_requests, 0);
  EXPECT_EQ(server_->stats().chat_requests, 2);
}

TEST_F(ClientServer, NSamplesAndFanOutGiveTheSameVotes) {
  LlmServerOptions o = ServerOptions();
  o.seed = 7;
  auto server = StartServer(o);
  ASSERT_TRUE(server);
  LlmClientConfig with_n = ClientConfig(*server);
  with_n.supports_n = NSupport::kYes;
  with_n.seed = 11;
  LlmClientConfig fan_out = with_n;
  fan_out.supports_n = NSupport::kNo;
  auto a = MakeClient(with_n);
  auto b = MakeClient(fan_out);
  for (VotePolarity polarity : {VotePolarity::kPositive, VotePolarity::kNegative}) {
    const int64_t before = server->stats().chat_requests;
    ChatResponse ra = RunOne(*a, ShfRequest(polarity, 5, 1.0));
    EXPECT_EQ(server->stats().chat_requests - before, 1);
    ChatResponse rb = RunOne(*b, ShfRequest(polarity, 5, 1.0));
    EXPECT_EQ(server->stats().chat_requests - before, 6);
    ASSERT_TRUE(ra.ok() && rb.ok());
    ASSERT_EQ(ra.choices.size(), 5u);
    ASSERT_EQ(rb.choices.size(), 5u);
    std::vector<std::string> ta, tb;
    for (int i = 0; i < 5; ++i) {
      ta.push_back(ra.choices[i].content);
      tb.push_back(rb.choices[i].content);
    }
    EXPECT_EQ(ta, tb);
    EXPECT_EQ(CountShfVotes(ta, 3), CountShfVotes(tb, 3));
    // n bills the prompt once, fan-out five times.
    EXPECT_EQ(ra.usage.prompt_tokens * 5, rb.usage.prompt_tokens);
    EXPECT_EQ(ra.usage.completion_tokens, rb.usage.completion_tokens);
  }
}

// A client that starts out asking for n samples in one request, against a server whose n_mode is `mode`: three
// samples come back, and the client has learnt not to ask for n.
class ClientServerNMode : public ClientServer {
 protected:
  ChatResponse ThreeSamples(ServerNMode mode) {
    LlmServerOptions o = ServerOptions();
    o.n_mode = mode;
    if (!Start(o)) return ChatResponse{};
    EXPECT_TRUE(client_->supports_n());
    ChatResponse r = RunOne(*client_, ShfRequest(VotePolarity::kPositive, 3, 1.0));
    EXPECT_TRUE(r.ok()) << r.error;
    EXPECT_EQ(r.choices.size(), 3u);
    EXPECT_FALSE(client_->supports_n());
    return r;
  }
};

TEST_F(ClientServerNMode, AutoDetectsServersThatRejectN) {
  const ChatResponse r = ThreeSamples(ServerNMode::kReject);  // llama.cpp
  ASSERT_TRUE(server_);
  EXPECT_EQ(r.retries, 0);
  EXPECT_EQ(server_->stats().chat_requests, 4);  // the rejected n-request, then 3 singles
}

TEST_F(ClientServerNMode, AutoDetectsServersThatIgnoreN) {
  ThreeSamples(ServerNMode::kIgnore);  // Ollama
  ASSERT_TRUE(server_);
  EXPECT_EQ(server_->stats().chat_requests, 3);  // one n-request answered once, then 2 singles
}

TEST_F(ClientServer, ApiKeyNeverAppearsInErrorsOrLogs) {
  const std::string secret = "sk-test-SECRET-4f9a2b7c1d";
  setenv("BN_TEST_LLM_CLIENT_KEY", secret.c_str(), 1);
  setenv("BN_TEST_LLM_SERVER_KEY", "sk-server-expects-another-key", 1);
  LlmServerOptions o = ServerOptions();
  o.api_key_env = "BN_TEST_LLM_SERVER_KEY";
  server_ = StartServer(o);
  ASSERT_TRUE(server_);
  LlmClientConfig c = CachingClientConfig("llm_key_cache.sqlite");
  const std::string cache_path = c.cache_path;
  c.api_key_env = "BN_TEST_LLM_CLIENT_KEY";
  SetLogLevel(LogLevel::kDebug);
  ::testing::internal::CaptureStderr();
  ChatResponse r;
  {
    auto client = MakeClient(c);
    r = RunOne(*client, ShfRequest());
  }
  const std::string logs = ::testing::internal::GetCapturedStderr();
  SetLogLevel(LogLevel::kInfo);
  EXPECT_EQ(r.status, ChatStatus::kHttpError);
  EXPECT_EQ(r.http_status, 401);
  EXPECT_EQ(server_->stats().auth_failures, 1);
  EXPECT_NE(r.error.find("Incorrect API key provided"), std::string::npos) << r.error;  // the server did echo it
  EXPECT_EQ(r.error.find(secret), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("[redacted]"), std::string::npos);
  EXPECT_EQ(logs.find(secret), std::string::npos) << logs;
  EXPECT_FALSE(logs.empty());  // the failure was logged (without the key)

  // With the right key the request succeeds, and the key is not in the cache file either.
  setenv("BN_TEST_LLM_SERVER_KEY", secret.c_str(), 1);
  LlmServerOptions o2 = o;
  auto server2 = StartServer(o2);
  ASSERT_TRUE(server2);
  c.base_url = server2->base_url();
  {
    auto client = MakeClient(c);
    ChatResponse ok = RunOne(*client, ShfRequest());
    EXPECT_TRUE(ok.ok()) << ok.error;
  }
  std::ifstream in(cache_path, std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  EXPECT_GT(bytes.str().size(), 0u);
  EXPECT_EQ(bytes.str().find(secret), std::string::npos);
}

TEST_F(ClientServer, VisionRequestWithADataUrl) {
  ASSERT_TRUE(Start());
  ChatRequest req;
  req.messages = IntuitionMessages(InstructNavGoal("bed"), "Explore-nightstand",
                                   JpegDataUrl(std::string("\xff\xd8\xff\xe0 not really a jpeg", 22)));
  req.temperature = 0;
  ChatResponse r = RunOne(*client_, req);
  ASSERT_TRUE(r.ok()) << r.error;
  auto d = ParseIntuitionAnswer(r.choices.at(0).content);
  ASSERT_TRUE(d.ok()) << r.choices.at(0).content;
  EXPECT_EQ(*d, 1);
  EXPECT_GT(r.usage.prompt_tokens, 85);  // the image counts
}

TEST_F(ClientServer, ManyConcurrentRequestsFromManyThreads) {
  LlmServerOptions o = ServerOptions();
  o.latency_ms = 5;
  o.latency_jitter_ms = 10;
  ASSERT_TRUE(Start(o, [](LlmClientConfig& c) { c.max_in_flight = 32; }));
  constexpr int kThreads = 4, kPerThread = 100;
  std::vector<std::vector<RequestId>> ids(kThreads);
  std::atomic<int> submitted{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < kPerThread; ++i) {
        ChatRequest req = ShfRequest(i % 2 ? VotePolarity::kNegative : VotePolarity::kPositive, 1, 1.0);
        req.seed = static_cast<uint64_t>(t * kPerThread + i);
        ids[t].push_back(client_->Submit(std::move(req)));
        ++submitted;
      }
    });
  }
  // Pump on this thread while the others submit, as the simulation loop does.
  const auto t0 = Clock::now();
  while (submitted.load() < kThreads * kPerThread && MsSince(t0) < 10000) client_->Pump();
  for (auto& th : threads) th.join();
  ASSERT_TRUE(client_->WaitAll(30000));
  int ok = 0;
  for (const auto& list : ids) {
    for (RequestId id : list) {
      auto r = client_->TakeResult(id);
      ASSERT_TRUE(r.has_value());
      ok += r->ok();
    }
  }
  EXPECT_EQ(ok, kThreads * kPerThread);
  EXPECT_EQ(server_->stats().chat_requests, kThreads * kPerThread);
  EXPECT_EQ(client_->Stats().completed, kThreads * kPerThread);
  EXPECT_TRUE(client_->CompletedIds().empty());
}

size_t Collect(char* data, size_t size, size_t n, void* out) {
  static_cast<std::string*>(out)->append(data, size * n);
  return size * n;
}

std::string Get(const std::string& url, long* status) {
  CURL* e = curl_easy_init();
  std::string body;
  curl_easy_setopt(e, CURLOPT_URL, url.c_str());
  curl_easy_setopt(e, CURLOPT_WRITEFUNCTION, &Collect);
  curl_easy_setopt(e, CURLOPT_WRITEDATA, &body);
  curl_easy_setopt(e, CURLOPT_TIMEOUT_MS, 5000L);
  curl_easy_perform(e);
  curl_easy_getinfo(e, CURLINFO_RESPONSE_CODE, status);
  curl_easy_cleanup(e);
  return body;
}

TEST(Server, ModelsAndHealthEndpoints) {
  auto server = StartServer();
  ASSERT_TRUE(server);
  long status = 0;
  const std::string models = Get(server->base_url() + "/models", &status);
  EXPECT_EQ(status, 200);
  EXPECT_NE(models.find("\"batchnav-cooccurrence\""), std::string::npos) << models;
  const std::string health = Get("http://127.0.0.1:" + std::to_string(server->port()) + "/health", &status);
  EXPECT_EQ(status, 200);
  EXPECT_NE(health.find("ok"), std::string::npos);
}

TEST(Server, StopsAfterMaxRequests) {
  LlmServerOptions o = ServerOptions();
  o.max_requests = 3;
  auto server = StartServer(o);
  ASSERT_TRUE(server);
  std::atomic<bool> returned{false};
  std::thread waiter([&] {
    server->Wait();
    returned = true;
  });
  auto client = MakeClient(ClientConfig(*server));
  for (int i = 0; i < 3; ++i) {
    ChatResponse r = RunOne(*client, ShfRequest(VotePolarity::kPositive, 1, 1.0));
    EXPECT_TRUE(r.ok()) << r.error;
  }
  for (int i = 0; i < 500 && !returned; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_TRUE(returned.load());
  if (!returned) server->Stop();
  waiter.join();
}

TEST(Server, RejectsBadOptions) {
  LlmServerOptions o = ServerOptions();
  o.faults = {"418"};
  EXPECT_FALSE(LlmServer::Start(o).ok());
  o = ServerOptions();
  o.backend = "gpt";
  EXPECT_FALSE(LlmServer::Start(o).ok());
  o = ServerOptions();
  o.cooccurrence_path = "/nonexistent.yaml";
  EXPECT_FALSE(LlmServer::Start(o).ok());
}

TEST(Server, LocalTokenRule) {
  EXPECT_EQ(LocalTokenCount(""), 0);
  EXPECT_EQ(LocalTokenCount("abcd"), 1);
  EXPECT_EQ(LocalTokenCount("abcde"), 2);
  EXPECT_EQ(LocalTokenCount("Answer: 3"), 4);  // "Answer" 2, ":" 1, "3" 1
}

}  // namespace
}  // namespace bn::llm
