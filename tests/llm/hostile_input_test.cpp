// Bytes from outside (HTTP requests to serve-llm, replies from an LLM server) must never crash batchnav.
#include <curl/curl.h>
#include <gtest/gtest.h>

#include <string>

#include "src/llm/chat.h"
#include "src/llm/prompts.h"
#include "src/llm/server.h"

namespace bn::llm {
namespace {

std::string Nested(int depth) { return std::string(static_cast<size_t>(depth), '[') + std::string(static_cast<size_t>(depth), ']'); }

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
  const std::string body = R"({"model": "m", "messages": [{"role": "user", "content": "hi", "x": )" + Nested(200000) + "}]}";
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
  for (const std::string body : {std::string(R"({"model": 5, "messages": [{"role": "user", "content": "hi"}]})"),
                                 std::string(R"({"messages": [{"role": "user", "content": [{"type": 1}]}]})"),
                                 std::string("\xff\xfe"), std::string(R"({"n": 18446744073709551615, "messages": []})")}) {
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
  const std::string body = R"({"choices": [{"index": 0, "message": {"role": "assistant", "content": "ok"}}], "x": )" +
                           Nested(100000) + "}";
  auto parsed = ParseChatCompletionBody(body);
  ASSERT_FALSE(parsed.ok());
  EXPECT_NE(parsed.status().message().find("nested deeper than"), std::string::npos) << parsed.status().message();
  EXPECT_TRUE(ParseErrorBody(R"({"error": {"message": )" + Nested(100000) + "}}").message.empty());
}

}  // namespace
}  // namespace bn::llm
