#pragma once
// gzip for the API's large answers. Debian's httplib 0.11 compresses only exact Content-Types,
// and with brotli at its slowest quality when the client offers `br` (seconds for a large JSON;
// web/API_SHAPES.md, "Compression"), so the API's Content-Types carry a charset that keeps it out,
// and this post-routing step gzips instead, at zlib's fastest level: a 10 000-run campaign's
// /fits is 17 MB of JSON (its Γ̇ curves, one per run), about 2 MB gzipped.
#include <cstddef>
#include <string>
#include <string_view>

namespace httplib {
struct Request;
struct Response;
}  // namespace httplib

namespace granular::server {

// Answers this long or longer are compressed (a smaller one is not worth a round of deflate).
inline constexpr std::size_t kCompressFromBytes = 64 * 1024;

// Whether an Accept-Encoding header offers gzip (a token "gzip" or "*" without q=0).
bool accepts_gzip(std::string_view accept_encoding);

// The gzip stream (RFC 1952) of `body`, at zlib's fastest level.
std::string gzip(std::string body);

// For httplib's post-routing handler: a 200 answer of kCompressFromBytes or more to a request that
// accepts gzip, not already encoded, is replaced by its gzip stream, with Content-Encoding,
// Content-Length and Vary set to match.
void compress_large_answer(const httplib::Request& request, httplib::Response& response);

}  // namespace granular::server
