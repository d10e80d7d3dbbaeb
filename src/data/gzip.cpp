#include "src/data/gzip.h"

#include <zlib.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace bn {

namespace fs = std::filesystem;

namespace {

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

bool LooksGzipped(std::string_view bytes) {
  return bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1f &&
         static_cast<unsigned char>(bytes[1]) == 0x8b;
}

Result<std::string> GunzipBytes(std::string_view gz, const std::string& name) {
  if (!LooksGzipped(gz)) return ParseError(name + ": not gzip data (bad magic bytes)");
  if (gz.size() > std::numeric_limits<uInt>::max()) return IoError(name + ": file too large for zlib");
  std::string out;
  z_stream zs{};
  // 16 + MAX_WBITS: gzip wrapper only, so a zlib or raw stream is rejected.
  if (inflateInit2(&zs, 16 + MAX_WBITS) != Z_OK) return Internal("zlib inflateInit2 failed");
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(gz.data()));
  zs.avail_in = static_cast<uInt>(gz.size());
  char buf[1 << 16];
  int rc = Z_OK;
  while (true) {
    zs.next_out = reinterpret_cast<Bytef*>(buf);
    zs.avail_out = sizeof(buf);
    rc = inflate(&zs, Z_NO_FLUSH);
    out.append(buf, sizeof(buf) - zs.avail_out);
    if (rc == Z_STREAM_END) {
      // Another member may follow; trailing zero padding is tolerated like gzip(1) does.
      bool rest_is_zero = true;
      for (uInt i = 0; i < zs.avail_in; ++i) rest_is_zero &= zs.next_in[i] == 0;
      if (rest_is_zero) break;
      if (zs.avail_in < 2 || zs.next_in[0] != 0x1f || zs.next_in[1] != 0x8b) {
        inflateEnd(&zs);
        return ParseError(name + ": trailing garbage after the gzip data");
      }
      inflateReset(&zs);
      continue;
    }
    if (rc == Z_OK) continue;
    if (rc == Z_BUF_ERROR && zs.avail_in == 0) {
      inflateEnd(&zs);
      return ParseError(name + ": truncated gzip data (the stream ends before its end marker)");
    }
    std::string msg = zs.msg ? zs.msg : "zlib error " + std::to_string(rc);
    inflateEnd(&zs);
    return ParseError(name + ": corrupt gzip data: " + msg);
  }
  inflateEnd(&zs);
  return out;
}

Result<std::string> GzipBytes(std::string_view data) {
  if (data.size() > std::numeric_limits<uInt>::max()) return IoError("data too large for one gzip member");
  z_stream zs{};
  if (deflateInit2(&zs, 6, Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
    return Internal("zlib deflateInit2 failed");
  }
  // Fixed header fields: without them the output would still be stable, but being explicit keeps the
  // byte-for-byte guarantee independent of zlib's defaults.
  gz_header header{};
  header.time = 0;
  header.os = 3;
  deflateSetHeader(&zs, &header);
  std::string out;
  out.resize(deflateBound(&zs, static_cast<uLong>(data.size())) + 32);
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  zs.avail_in = static_cast<uInt>(data.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  int rc = deflate(&zs, Z_FINISH);
  if (rc != Z_STREAM_END) {
    deflateEnd(&zs);
    return Internal("zlib deflate did not finish (rc " + std::to_string(rc) + ")");
  }
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

Result<std::string> ReadFileBytes(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return NotFound(path + ": no such file");
  if (fs::is_directory(path, ec)) return IoError(path + ": is a directory, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return IoError(path + ": cannot open: " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return IoError(path + ": read failed");
  return ss.str();
}

Result<std::string> ReadMaybeGzipFile(const std::string& path) {
  BN_ASSIGN_OR_RETURN(std::string bytes, ReadFileBytes(path));
  if (LooksGzipped(bytes)) return GunzipBytes(bytes, path);
  if (EndsWith(path, ".gz"))
    return ParseError(path + ": not gzip data (bad magic bytes) although the name ends in .gz");
  return bytes;
}

Status WriteFileBytes(const std::string& path, std::string_view bytes) {
  std::error_code ec;
  fs::path p(path);
  if (p.has_parent_path()) {
    fs::create_directories(p.parent_path(), ec);
    if (ec) return IoError(path + ": cannot create folder " + p.parent_path().string() + ": " + ec.message());
  }
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return IoError(tmp + ": cannot open for writing: " + std::strerror(errno));
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) return IoError(tmp + ": write failed");
  }
  fs::rename(tmp, path, ec);
  if (ec) return IoError(path + ": cannot rename from " + tmp + ": " + ec.message());
  return Status::Ok();
}

Status WriteMaybeGzipFile(const std::string& path, std::string_view data) {
  if (!EndsWith(path, ".gz")) return WriteFileBytes(path, data);
  BN_ASSIGN_OR_RETURN(std::string gz, GzipBytes(data));
  return WriteFileBytes(path, gz);
}

}  // namespace bn
