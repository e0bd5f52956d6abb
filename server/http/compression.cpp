#include "server/http/compression.hpp"

#include <httplib.h>
#include <zlib.h>

#include <cctype>
#include <stdexcept>
#include <utility>

namespace granular::server {
namespace {

std::string_view trimmed(std::string_view text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front()))) text.remove_prefix(1);
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.remove_suffix(1);
  return text;
}

// "q=0", "q=0.0", "q=0.000": the coding is refused (RFC 9110, 12.4.2).
bool refused(std::string_view parameters) {
  const auto q = parameters.find("q=");
  if (q == std::string_view::npos) return false;
  const std::string_view value = trimmed(parameters.substr(q + 2));
  if (value.empty() || value.front() != '0') return false;
  for (char c : value.substr(1))
    if (c != '.' && c != '0') return false;
  return true;
}

}  // namespace

bool accepts_gzip(std::string_view accept_encoding) {
  while (!accept_encoding.empty()) {
    const auto comma = accept_encoding.find(',');
    const std::string_view item = accept_encoding.substr(0, comma);
    accept_encoding = comma == std::string_view::npos ? std::string_view{} : accept_encoding.substr(comma + 1);
    const auto semicolon = item.find(';');
    const std::string_view coding = trimmed(item.substr(0, semicolon));
    const std::string_view parameters = semicolon == std::string_view::npos ? "" : item.substr(semicolon + 1);
    if ((coding == "gzip" || coding == "*") && !refused(parameters)) return true;
  }
  return false;
}

std::string gzip(std::string body) {
  z_stream stream{};
  // windowBits 15 + 16: a gzip header and trailer around the deflate stream
  if (deflateInit2(&stream, Z_BEST_SPEED, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw std::runtime_error("gzip: deflateInit2 failed");
  std::string out(deflateBound(&stream, static_cast<uLong>(body.size())), '\0');
  // zlib takes a non-const input pointer (httplib includes zlib.h first, without ZLIB_CONST): the
  // body is a copy of its own
  stream.next_in = reinterpret_cast<Bytef*>(body.data());
  stream.avail_in = static_cast<uInt>(body.size());
  stream.next_out = reinterpret_cast<Bytef*>(out.data());
  stream.avail_out = static_cast<uInt>(out.size());
  const int result = deflate(&stream, Z_FINISH);
  out.resize(stream.total_out);
  deflateEnd(&stream);
  if (result != Z_STREAM_END) throw std::runtime_error("gzip: deflate did not finish");
  return out;
}

void compress_large_answer(const httplib::Request& request, httplib::Response& response) {
  if (response.status != 200 || response.body.size() < kCompressFromBytes ||
      response.has_header("Content-Encoding") || !accepts_gzip(request.get_header_value("Accept-Encoding")))
    return;
  response.body = gzip(std::move(response.body));
  // httplib set Content-Length before this handler runs.
  response.headers.erase("Content-Length");
  response.set_header("Content-Length", std::to_string(response.body.size()));
  response.set_header("Content-Encoding", "gzip");
  response.set_header("Vary", "Accept-Encoding");
}

}  // namespace granular::server
