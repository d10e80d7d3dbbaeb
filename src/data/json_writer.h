#pragma once
// A small streaming JSON writer whose output matches Python's json.dumps with default settings:
// separators ", " and ": ", ensure_ascii escaping, floats as repr() (shortest round-trip digits, ".0" on
// integral values, exponent form below 1e-4 and from 1e16 on). Habitat writes its episode files with
// Python's json module, so files we write look like theirs and parse back to the same doubles.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "src/core/python_float.h"  // AppendPythonFloat
#include "src/core/status.h"

namespace bn {

// Appends a JSON string literal with Python's ensure_ascii escaping. Returns false on invalid UTF-8
// (nothing sensible can be written then; the caller reports it).
bool AppendJsonString(std::string* out, std::string_view s);

class JsonWriter {
 public:
  void BeginObject();
  void EndObject();
  void BeginArray();
  void EndArray();
  // Inside an object: the next value's key.
  void Key(std::string_view key);
  void String(std::string_view s);
  void Double(double v);
  void Int(int64_t v);
  void UInt(uint64_t v);
  void Bool(bool v);
  void Null();
  // A complete JSON value written verbatim (already in this writer's style).
  void Raw(std::string_view json_text);

  // The first problem met (a non-finite number, invalid UTF-8), with the key path where it happened.
  const Status& status() const { return status_; }
  const std::string& text() const { return out_; }
  std::string Take() { return std::move(out_); }

 private:
  void BeforeValue();
  void Open(char bracket);  // a container starts: nothing written in it yet
  void Close(char bracket);
  void Fail(const std::string& what);

  std::string out_;
  std::vector<bool> first_;        // one per open container: nothing written in it yet
  std::vector<std::string> keys_;  // key path, for error messages
  bool after_key_ = false;
  Status status_;
};

}  // namespace bn
