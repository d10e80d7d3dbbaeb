#include "src/data/json_writer.h"

#include <cstdio>

#include "src/core/text.h"

namespace bn {

namespace {

void AppendU16Escape(std::string* out, unsigned cp) {
  char buf[8];
  std::snprintf(buf, sizeof(buf), "\\u%04x", cp);
  out->append(buf);
}

}  // namespace

bool AppendJsonString(std::string* out, std::string_view s) {
  out->push_back('"');
  for (size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      switch (c) {
        case '"': out->append("\\\""); break;
        case '\\': out->append("\\\\"); break;
        case '\n': out->append("\\n"); break;
        case '\r': out->append("\\r"); break;
        case '\t': out->append("\\t"); break;
        case '\b': out->append("\\b"); break;
        case '\f': out->append("\\f"); break;
        default:
          if (c < 0x20 || c == 0x7f) {  // Python escapes everything outside ' '..'~'
            AppendU16Escape(out, c);
          } else {
            out->push_back(static_cast<char>(c));
          }
      }
      ++i;
      continue;
    }
    // Decode one UTF-8 sequence, then escape it as Python does (surrogate pairs above U+FFFF).
    unsigned cp;
    if (!DecodeUtf8(s, &i, &cp)) return false;
    if (cp >= 0x10000) {
      cp -= 0x10000;
      AppendU16Escape(out, 0xd800 + (cp >> 10));
      AppendU16Escape(out, 0xdc00 + (cp & 0x3ff));
    } else {
      AppendU16Escape(out, cp);
    }
  }
  out->push_back('"');
  return true;
}

void JsonWriter::Fail(const std::string& what) {
  if (!status_.ok()) return;
  std::string path;
  for (const auto& k : keys_) {
    if (k.empty()) continue;
    if (!path.empty()) path += '.';
    path += k;
  }
  status_ = InvalidArgument(what + (path.empty() ? "" : " at '" + path + "'"));
}

void JsonWriter::BeforeValue() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  if (!first_.empty()) {
    if (!first_.back()) out_.append(", ");
    first_.back() = false;
  }
}

void JsonWriter::Open(char bracket) {
  BeforeValue();
  out_.push_back(bracket);
  first_.push_back(true);
  keys_.emplace_back();
}

void JsonWriter::Close(char bracket) {
  out_.push_back(bracket);
  first_.pop_back();
  keys_.pop_back();
}

void JsonWriter::BeginObject() { Open('{'); }
void JsonWriter::EndObject() { Close('}'); }
void JsonWriter::BeginArray() { Open('['); }
void JsonWriter::EndArray() { Close(']'); }

void JsonWriter::Key(std::string_view key) {
  BeforeValue();
  if (!keys_.empty()) keys_.back() = std::string(key);
  if (!AppendJsonString(&out_, key)) Fail("invalid UTF-8 in a key");
  out_.append(": ");
  after_key_ = true;
}

void JsonWriter::String(std::string_view s) {
  BeforeValue();
  if (!AppendJsonString(&out_, s)) {
    Fail("invalid UTF-8 in a string");
    out_.append("\"\"");
  }
}

void JsonWriter::Double(double v) {
  BeforeValue();
  if (!AppendPythonFloat(&out_, v)) {
    Fail("non-finite number (" + std::to_string(v) + ")");
    out_.append("null");
  }
}

void JsonWriter::Int(int64_t v) {
  BeforeValue();
  out_.append(std::to_string(v));
}

void JsonWriter::UInt(uint64_t v) {
  BeforeValue();
  out_.append(std::to_string(v));
}

void JsonWriter::Bool(bool v) {
  BeforeValue();
  out_.append(v ? "true" : "false");
}

void JsonWriter::Null() {
  BeforeValue();
  out_.append("null");
}

void JsonWriter::Raw(std::string_view json_text) {
  BeforeValue();
  out_.append(json_text);
}

}  // namespace bn
