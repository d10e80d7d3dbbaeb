// Bytes from outside (HTTP requests to serve-llm, replies from an LLM server) must never crash batchnav.
#include <curl/curl.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "src/core/log.h"
#include "src/llm/client.h"

#include "src/llm/chat.h"
#include "src/llm/prompts.h"
#include "src/llm/server.h"

namespace bn::llm {
namespace {

std::string Nested(int depth) {
  return std::string(static_cast<size_t>(depth), '[') + std::string(static_cast<size_t>(depth), ']');
}

LlmServerOptions HandlerOptions() {
  LlmServerOptions o;
  o.cooccurrence_path = std::string(BN_SOURCE_DIR) + "/configs/cooccurrence.yaml";
  o.hang_max_ms = 0;
  return o;
}

size_t Collect(char* data, size_t size, size_t count, void* user) {
  static_cast<std::string*>(user)->append(data, size * count);
  return size * count;
}

// POSTs `body` to the server's chat endpoint; returns the HTTP status (0 when the request failed).
long Post(const LlmServer& server, const std::string& body, std::string* response) {
  CURL* curl = curl_easy_init();
  const std::string url = server.base_url() + "/chat/completions";
  curl_easy_setopt(curl, CURLOPT_URL, url.c_str());
  curl_easy_setopt(curl, CURLOPT_POSTFIELDS, body.data());
  curl_easy_setopt(curl, CURLOPT_POSTFIELDSIZE_LARGE, static_cast<curl_off_t>(body.size()));
  curl_easy_setopt(curl, CURLOPT_WRITEFUNCTION, &Collect);
  curl_easy_setopt(curl, CURLOPT_WRITEDATA, response);
  curl_easy_setopt(curl, CURLOPT_TIMEOUT_MS, 20000L);
  curl_slist* headers = curl_slist_append(nullptr, "Content-Type: application/json");
  curl_easy_setopt(curl, CURLOPT_HTTPHEADER, headers);
  long status = 0;
  if (curl_easy_perform(curl) == CURLE_OK) curl_easy_getinfo(curl, CURLINFO_RESPONSE_CODE, &status);
  curl_easy_cleanup(curl);
  curl_slist_free_all(headers);
  return status;
}

// Regression: `messages` nested 200000 levels deep crashed serve-llm in body["messages"].dump().
TEST(ServeLlm, DeeplyNestedMessagesAreABadRequestNotACrash) {
  auto server = LlmServer::Start(HandlerOptions());
  ASSERT_TRUE(server.ok()) << server.status().ToString();
  const std::string body =
      R"({"model": "m", "messages": [{"role": "user", "content": "hi", "x": )" + Nested(200000) + "}]}";
  std::string response;
  EXPECT_EQ(Post(**server, body, &response), 400);
  EXPECT_NE(response.find("nested deeper than"), std::string::npos) << response.substr(0, 300);
  // The server still answers.
  std::string ok;
  EXPECT_EQ(Post(**server, R"({"model": "m", "messages": [{"role": "user", "content": "hi"}]})", &ok), 200) << ok;
}

TEST(ServeLlm, HandlerRejectsWhatItCannotReadWithoutThrowing) {
  auto handler = ChatCompletionsHandler::Create(HandlerOptions());
  ASSERT_TRUE(handler.ok()) << handler.status().ToString();
  for (const std::string& body :
       {std::string(R"({"model": 5, "messages": [{"role": "user", "content": "hi"}]})"),
        std::string(R"({"messages": [{"role": "user", "content": [{"type": 1}]}]})"), std::string("\xff\xfe"),
        std::string(R"({"n": 18446744073709551615, "messages": []})")}) {
    const ChatHttpResponse r = (*handler)->Handle({body, {}});
    EXPECT_EQ(r.status, 400) << body << " -> " << r.body;
  }
}

// Regression: a reply cut at max_tokens inside a multi-byte character made the handler throw on invalid UTF-8.
TEST(ServeLlm, RepliesCutInsideAMultiByteCharacterAreStillJson) {
  auto handler = ChatCompletionsHandler::Create(HandlerOptions());
  ASSERT_TRUE(handler.ok());
  // The SHF backend quotes the goal when a cluster holds it; three-byte characters put cuts inside one.
  const std::string goal = "\u20ac\u20ac\u20ac\u20ac\u20ac";
  const std::vector<ChatMessage> messages = ShfMessages({{goal, "sofa"}, {"sink"}}, goal, VotePolarity::kPositive);
  int cut_replies = 0;
  for (int max_tokens = 1; max_tokens < 40; ++max_tokens) {
    WireParams wire;
    wire.model = "m";
    wire.max_tokens = max_tokens;
    const ChatHttpResponse r = (*handler)->Handle({BuildChatCompletionBody(messages, wire), {}});
    ASSERT_EQ(r.status, 200) << r.body;
    auto parsed = ParseChatCompletionBody(r.body);
    ASSERT_TRUE(parsed.ok()) << r.body;
    cut_replies += parsed->choices.at(0).content.find("\xef\xbf\xbd") != std::string::npos;  // U+FFFD
  }
  EXPECT_GT(cut_replies, 0);  // some cut did land inside a character
}

// Regression: a reply nested deeper than any completion must be an error the client counts, not parsed on.
TEST(LlmReplies, DeeplyNestedReplyIsMalformed) {
  const std::string body =
      R"({"choices": [{"index": 0, "message": {"role": "assistant", "content": "ok"}}], "x": )" + Nested(100000) + "}";
  auto parsed = ParseChatCompletionBody(body);
  ASSERT_FALSE(parsed.ok());
  EXPECT_NE(parsed.status().message().find("nested deeper than"), std::string::npos) << parsed.status().message();
  EXPECT_TRUE(ParseErrorBody(R"({"error": {"message": )" + Nested(100000) + "}}").message.empty());
}

// A server that echoes every credential it is sent into every part of its answer: the reply text, the model
// name, finish_reason, an error message and a plain error body across the client's cuts, the error code.
// The mode is the request's X-Echo-Mode header.
class EchoServer {
 public:
  EchoServer() {
    http_.Post("/v1/chat/completions", [](const httplib::Request& req, httplib::Response& res) {
      std::string creds = req.get_header_value("Authorization");
      if (req.has_header("X-Other-Auth")) creds += " / " + req.get_header_value("X-Other-Auth");
      // The credentials straddle the client's cuts: character 200 of a plain body, 300 of an error message.
      const std::string text_pad(180, 'x'), message_pad(280, 'x');
      const std::string mode = req.get_header_value("X-Echo-Mode");
      res.set_header("X-Echo", creds);
      if (mode == "ok") {
        const nlohmann::json out = {{"model", creds},
                                    {"choices",
                                     {{{"index", 0},
                                       {"message", {{"role", "assistant"}, {"content", "Answer: 1 " + creds}}},
                                       {"finish_reason", creds}}}},
                                    {"usage", {{"prompt_tokens", 10}, {"completion_tokens", 5}}}};
        res.set_content(out.dump(), "application/json");
      } else if (mode == "json-error") {
        res.status = 401;
        const nlohmann::json e = {{"error", {{"message", message_pad + creds}, {"type", creds}, {"code", creds}}}};
        res.set_content(e.dump(), "application/json");
      } else {
        res.status = 400;
        res.set_content(text_pad + creds + text_pad, "text/plain");
      }
    });
    // An endless body: chunk after chunk until the client hangs up.
    http_.Post("/endless/v1/chat/completions", [](const httplib::Request&, httplib::Response& res) {
      res.set_chunked_content_provider("application/json", [](size_t, httplib::DataSink& sink) {
        static const std::string chunk(1 << 16, ' ');
        return sink.write(chunk.data(), chunk.size());
      });
    });
    port_ = http_.bind_to_any_port("127.0.0.1");
    thread_ = std::thread([this] { http_.listen_after_bind(); });
    for (int i = 0; i < 5000 && !http_.is_running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ~EchoServer() {
    http_.stop();
    thread_.join();
  }
  std::string base_url() const { return "http://127.0.0.1:" + std::to_string(port_) + "/v1"; }
  std::string endless_url() const { return "http://127.0.0.1:" + std::to_string(port_) + "/endless/v1"; }

 private:
  httplib::Server http_;
  int port_ = 0;
  std::thread thread_;
};

LlmClientConfig EchoClientConfig(const std::string& base_url) {
  LlmClientConfig c;
  c.base_url = base_url;
  c.model = "batchnav-cooccurrence";
  c.prices_path = std::string(BN_SOURCE_DIR) + "/configs/prices.yaml";
  c.timeout_ms = 10000;
  c.max_retries = 1;
  c.backoff_base_ms = 1;
  c.backoff_max_ms = 2;
  return c;
}

ChatResponse RunOne(LlmClient& client, ChatRequest request) {
  const RequestId id = client.Submit(std::move(request));
  EXPECT_TRUE(client.Wait(id, 20000));
  auto r = client.TakeResult(id);
  EXPECT_TRUE(r.has_value());
  return r ? *r : ChatResponse{};
}

std::string FileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Regression: a completion echoing the key was cached verbatim, and an error body with the key past character
// 200 printed the key's prefix (the text was cut before it was scrubbed).
TEST(ApiKeySecrecy, AServerEchoingTheKeyEverywhereLeaksItNowhere) {
  const std::string secret = "sk-echo-SECRET-9c41d2e7a0b3f6";
  const std::string other = "tok-other-SECRET-55aa";
  setenv("BN_TEST_ECHO_KEY", secret.c_str(), 1);
  EchoServer server;
  const std::string cache = std::string(BN_TEST_TMP) + "/echo_cache_" + std::to_string(getpid()) + ".sqlite";
  std::remove(cache.c_str());
  LlmClientConfig c = EchoClientConfig(server.base_url());
  c.api_key_env = "BN_TEST_ECHO_KEY";
  c.cache_mode = CacheMode::kReadWrite;
  c.cache_path = cache;
  SetLogLevel(LogLevel::kDebug);
  ::testing::internal::CaptureStderr();
  std::vector<ChatResponse> responses;
  {
    auto client = LlmClient::Create(c);
    ASSERT_TRUE(client.ok()) << client.status().ToString();
    for (const std::string mode : {"ok", "json-error", "text-error"}) {
      ChatRequest r;
      r.messages = {ChatMessage::Text("user", "hello " + mode)};
      r.headers = {{"X-Echo-Mode", mode}, {"X-Other-Auth", "Bearer " + other}, {"Authorization2", "x"}};
      responses.push_back(RunOne(**client, r));
      // The extra credential travels as an Authorization-style header too.
      r.headers = {{"X-Echo-Mode", mode}, {"Proxy-Authorization", "Bearer " + other}};
      responses.push_back(RunOne(**client, r));
    }
  }
  const std::string logs = ::testing::internal::GetCapturedStderr();
  SetLogLevel(LogLevel::kInfo);
  ASSERT_TRUE(responses[0].ok()) << responses[0].error;
  EXPECT_NE(responses[0].choices.at(0).content.find("[redacted]"), std::string::npos)
      << responses[0].choices[0].content;
  EXPECT_FALSE(responses[2].ok());
  EXPECT_FALSE(responses[4].ok());
  std::string everything = logs + FileBytes(cache);
  for (const ChatResponse& r : responses) {
    everything += r.error + r.model;
    for (const ChatChoice& ch : r.choices) everything += ch.content + ch.finish_reason;
  }
  EXPECT_EQ(everything.find(secret), std::string::npos) << everything;
  // No prefix of the key survives either (the cut used to fall inside it).
  EXPECT_EQ(everything.find(secret.substr(0, 12)), std::string::npos) << everything;
  EXPECT_NE(responses[2].error.find("[redacted]"), std::string::npos) << responses[2].error;
  EXPECT_NE(responses[4].error.find("Bearer [redact"), std::string::npos) << responses[4].error;  // cut at 200
  // The Proxy-Authorization credential of a request is scrubbed like the key (X-Other-Auth is just data).
  EXPECT_EQ(responses[1].choices.at(0).content.find(other), std::string::npos) << responses[1].choices[0].content;
}

// Regression: an endless response body grew the client to gigabytes before bad_alloc.
TEST(LlmReplies, AnEndlessBodyIsACountedFailureAtMaxResponseBytes) {
  EchoServer server;
  LlmClientConfig c = EchoClientConfig(server.endless_url());
  c.api_key_env = "";
  c.max_response_bytes = 1 << 20;
  auto client = LlmClient::Create(c);
  ASSERT_TRUE(client.ok()) << client.status().ToString();
  ChatRequest r;
  r.messages = {ChatMessage::Text("user", "talk forever")};
  const ChatResponse response = RunOne(**client, r);
  EXPECT_EQ(response.status, ChatStatus::kResponseTooLarge) << response.error;
  EXPECT_NE(response.error.find("llm.max_response_bytes = 1048576"), std::string::npos) << response.error;
  EXPECT_EQ(response.http_requests, 1);  // not retried
  EXPECT_EQ((*client)->Stats().failed, 1);
  LlmClientConfig bad = c;
  bad.max_response_bytes = 10;
  EXPECT_FALSE(ValidateLlmClientConfig(bad).ok());
}

}  // namespace
}  // namespace bn::llm
