#pragma once
// A minimal OpenAI-compatible server for the InstructNav-GT tests whose replies are scripted per prompt kind
// (DCoN or intuition) and which records what it was sent (the panorama's data URL in particular). The
// batchnav LlmServer answers from its cooccurrence backend and cannot be told what to say.
#include <httplib.h>

#include <atomic>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

namespace bn::testing {

class ScriptedLlmServer {
 public:
  struct Request {
    bool intuition = false;
    std::string user_text;
    std::vector<std::string> image_urls;
  };
  // reply(the request, index of this request among those of its kind) -> the completion text.
  using Reply = std::function<std::string(const Request& request, int index)>;

  explicit ScriptedLlmServer(Reply reply) : reply_(std::move(reply)) {
    http_.Post("/v1/chat/completions",
               [this](const httplib::Request& req, httplib::Response& res) { Handle(req, res); });
    port_ = http_.bind_to_any_port("127.0.0.1");
    thread_ = std::thread([this] { http_.listen_after_bind(); });
  }
  ~ScriptedLlmServer() {
    http_.stop();
    thread_.join();
  }
  std::string base_url() const { return "http://127.0.0.1:" + std::to_string(port_) + "/v1"; }
  std::vector<Request> requests() const {
    std::lock_guard<std::mutex> lock(mu_);
    return requests_;
  }

 private:
  void Handle(const httplib::Request& req, httplib::Response& res) {
    const nlohmann::json body = nlohmann::json::parse(req.body);
    Request r;
    for (const auto& m : body["messages"]) {
      const auto& content = m["content"];
      std::string text;
      if (content.is_string()) {
        text = content.get<std::string>();
      } else {
        for (const auto& part : content) {
          if (part["type"] == "text") text += part["text"].get<std::string>();
          if (part["type"] == "image_url") r.image_urls.push_back(part["image_url"]["url"].get<std::string>());
        }
      }
      if (m["role"] == "system") r.intuition = text.find("Judgement") != std::string::npos;
      if (m["role"] == "user") r.user_text = text;
    }
    int index = 0;
    {
      std::lock_guard<std::mutex> lock(mu_);
      for (const auto& q : requests_) index += q.intuition == r.intuition;
      requests_.push_back(r);
    }
    const std::string content = reply_(r, index);
    nlohmann::json out = {
        {"id", "scripted"},
        {"object", "chat.completion"},
        {"created", 0},
        {"model", body.value("model", "")},
        {"choices",
         {{{"index", 0}, {"message", {{"role", "assistant"}, {"content", content}}}, {"finish_reason", "stop"}}}},
        {"usage", {{"prompt_tokens", 100}, {"completion_tokens", 20}, {"total_tokens", 120}}}};
    res.set_content(out.dump(), "application/json");
  }

  Reply reply_;
  httplib::Server http_;
  int port_ = 0;
  std::thread thread_;
  mutable std::mutex mu_;
  std::vector<Request> requests_;
};

}  // namespace bn::testing
