#include "src/data/gzip.h"

#include <gtest/gtest.h>

#include "tests/data/test_util.h"

namespace bn {
namespace {

std::string SampleText() {
  std::string s;
  for (int i = 0; i < 5000; ++i) s += "{\"episode_id\": \"" + std::to_string(i) + "\"}, ";
  return s;
}

TEST(Gzip, RoundTrips) {
  const std::string text = SampleText();
  auto gz = GzipBytes(text);
  ASSERT_TRUE(gz.ok()) << gz.status().ToString();
  EXPECT_TRUE(LooksGzipped(*gz));
  EXPECT_LT(gz->size(), text.size());
  auto back = GunzipBytes(*gz, "x.gz");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(*back, text);
}

TEST(Gzip, OutputIsDeterministicWithZeroMtime) {
  const std::string text = SampleText();
  auto a = GzipBytes(text);
  auto b = GzipBytes(text);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(*a, *b);
  // RFC 1952 header: ID1 ID2 CM FLG MTIME(4) XFL OS.
  ASSERT_GE(a->size(), 10u);
  EXPECT_EQ(static_cast<unsigned char>((*a)[2]), 8u);  // deflate
  EXPECT_EQ(static_cast<unsigned char>((*a)[3]), 0u);  // no name, comment or extra
  for (int i = 4; i < 8; ++i) EXPECT_EQ((*a)[i], 0) << "mtime byte " << i;
  EXPECT_EQ(static_cast<unsigned char>((*a)[9]), 3u);  // OS = Unix
}

TEST(Gzip, ReadsConcatenatedMembers) {
  auto a = GzipBytes("hello ");
  auto b = GzipBytes("world");
  ASSERT_TRUE(a.ok() && b.ok());
  auto back = GunzipBytes(*a + *b, "two.gz");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(*back, "hello world");
}

TEST(Gzip, TruncatedDataIsAParseErrorNamingTheFile) {
  auto gz = GzipBytes(SampleText());
  ASSERT_TRUE(gz.ok());
  auto back = GunzipBytes(gz->substr(0, gz->size() / 2), "content/Foo.json.gz");
  ASSERT_FALSE(back.ok());
  EXPECT_EQ(back.status().code(), StatusCode::kParseError);
  EXPECT_NE(back.status().message().find("content/Foo.json.gz"), std::string::npos);
  EXPECT_NE(back.status().message().find("truncated"), std::string::npos) << back.status().message();
}

TEST(Gzip, MissingTrailerIsTruncated) {
  auto gz = GzipBytes("short");
  ASSERT_TRUE(gz.ok());
  auto back = GunzipBytes(gz->substr(0, gz->size() - 4), "t.gz");  // CRC present, length missing
  ASSERT_FALSE(back.ok());
  EXPECT_NE(back.status().message().find("truncated"), std::string::npos) << back.status().message();
}

TEST(Gzip, BadCrcIsCorrupt) {
  auto gz = GzipBytes("some text to protect");
  ASSERT_TRUE(gz.ok());
  std::string bad = *gz;
  bad[bad.size() - 8] ^= 0x55;  // first CRC32 byte of the trailer
  auto back = GunzipBytes(bad, "crc.gz");
  ASSERT_FALSE(back.ok());
  EXPECT_EQ(back.status().code(), StatusCode::kParseError);
  EXPECT_NE(back.status().message().find("corrupt"), std::string::npos) << back.status().message();
}

TEST(Gzip, GarbageIsNotGzip) {
  auto back = GunzipBytes("this is not gzip at all", "g.gz");
  ASSERT_FALSE(back.ok());
  EXPECT_NE(back.status().message().find("not gzip"), std::string::npos);
}

TEST(Gzip, TrailingGarbageAfterTheStreamIsRejected) {
  auto gz = GzipBytes("abc");
  ASSERT_TRUE(gz.ok());
  auto back = GunzipBytes(*gz + "junk", "j.gz");
  ASSERT_FALSE(back.ok());
  EXPECT_NE(back.status().message().find("trailing garbage"), std::string::npos) << back.status().message();
}

TEST(GzipFiles, ReadMaybeGzipHandlesPlainGzipAndMissing) {
  const std::string dir = testing::FreshDir("gzip_files");
  ASSERT_TRUE(WriteMaybeGzipFile(dir + "/a.json", "{\"x\": 1}").ok());
  ASSERT_TRUE(WriteMaybeGzipFile(dir + "/sub/b.json.gz", "{\"y\": 2}").ok());
  auto a = ReadMaybeGzipFile(dir + "/a.json");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(*a, "{\"x\": 1}");
  auto raw_b = ReadFileBytes(dir + "/sub/b.json.gz");
  ASSERT_TRUE(raw_b.ok());
  EXPECT_TRUE(LooksGzipped(*raw_b));
  auto b = ReadMaybeGzipFile(dir + "/sub/b.json.gz");
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(*b, "{\"y\": 2}");
  auto missing = ReadMaybeGzipFile(dir + "/nope.json.gz");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find(dir + "/nope.json.gz"), std::string::npos);
}

TEST(GzipFiles, GzNameWithPlainContentIsAnError) {
  const std::string dir = testing::FreshDir("gzip_garbage");
  ASSERT_TRUE(WriteFileBytes(dir + "/x.json.gz", "\x01\x02garbage").ok());
  auto r = ReadMaybeGzipFile(dir + "/x.json.gz");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kParseError);
  EXPECT_NE(r.status().message().find("x.json.gz"), std::string::npos);
  EXPECT_NE(r.status().message().find("not gzip"), std::string::npos);
}

}  // namespace
}  // namespace bn
