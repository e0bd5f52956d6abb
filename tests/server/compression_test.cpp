// gzip of the API's large answers (server/http/compression.hpp): which Accept-Encoding headers
// offer it, that the stream inflates back to the body, and that the real server sends a large
// file compressed, and a small answer or a client that does not offer gzip as it is.
#include "server/http/compression.hpp"

#include <gtest/gtest.h>
#include <httplib.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "api_server.hpp"

namespace granular::server {
namespace {

std::string gunzip(const std::string& compressed) {
  z_stream stream{};
  EXPECT_EQ(inflateInit2(&stream, 15 + 16), Z_OK);
  std::string input = compressed, out;
  stream.next_in = reinterpret_cast<Bytef*>(input.data());
  stream.avail_in = static_cast<uInt>(input.size());
  char buffer[1 << 16];
  int result = Z_OK;
  while (result == Z_OK) {
    stream.next_out = reinterpret_cast<Bytef*>(buffer);
    stream.avail_out = sizeof buffer;
    result = inflate(&stream, Z_NO_FLUSH);
    out.append(buffer, sizeof buffer - stream.avail_out);
  }
  inflateEnd(&stream);
  EXPECT_EQ(result, Z_STREAM_END);
  return out;
}

TEST(Compression, AcceptEncodingOffersGzipByTokenOrStarButNotWithQZero) {
  EXPECT_TRUE(accepts_gzip("gzip"));
  EXPECT_TRUE(accepts_gzip("gzip, deflate, br"));
  EXPECT_TRUE(accepts_gzip("br;q=1.0, gzip;q=0.8"));
  EXPECT_TRUE(accepts_gzip("*"));
  EXPECT_FALSE(accepts_gzip(""));
  EXPECT_FALSE(accepts_gzip("br, deflate"));
  EXPECT_FALSE(accepts_gzip("gzip;q=0"));
  EXPECT_FALSE(accepts_gzip("gzip; q=0.000"));
  EXPECT_FALSE(accepts_gzip("x-gzip2"));
}

TEST(Compression, TheGzipStreamInflatesBackToTheBody) {
  std::string body;
  for (int k = 0; k < 20000; ++k) body += "{\"x\": " + std::to_string(k * 0.37) + "},";
  const std::string compressed = gzip(body);
  EXPECT_LT(compressed.size(), body.size() / 3);
  EXPECT_EQ(gunzip(compressed), body);
  EXPECT_EQ(gunzip(gzip("")), "");
}

TEST(Compression, OnlyALarge200AnswerToAClientOfferingGzipIsCompressed) {
  const std::string large(kCompressFromBytes, 'a'), small(kCompressFromBytes - 1, 'a');
  auto answer = [](const std::string& body, int status, const std::string& accept) {
    httplib::Request request;
    if (!accept.empty()) request.set_header("Accept-Encoding", accept);
    httplib::Response response;
    response.status = status;
    response.set_content(body, "application/json; charset=utf-8");
    response.set_header("Content-Length", std::to_string(body.size()));
    compress_large_answer(request, response);
    return response;
  };
  const httplib::Response compressed = answer(large, 200, "gzip, br");
  EXPECT_EQ(compressed.get_header_value("Content-Encoding"), "gzip");
  EXPECT_EQ(compressed.get_header_value("Vary"), "Accept-Encoding");
  EXPECT_EQ(compressed.get_header_value_count("Content-Length"), 1u);
  EXPECT_EQ(compressed.get_header_value("Content-Length"), std::to_string(compressed.body.size()));
  EXPECT_EQ(gunzip(compressed.body), large);
  EXPECT_EQ(answer(small, 200, "gzip").body, small);
  EXPECT_EQ(answer(large, 404, "gzip").body, large);
  EXPECT_EQ(answer(large, 200, "br").body, large);
  EXPECT_EQ(answer(large, 200, "").body, large);
}

using testing::ApiTest;

TEST_F(ApiTest, ALargeFileIsSentGzippedToABrowserAndAsItIsToAPlainClient) {
  const std::filesystem::path plotly = GRANULAR_SOURCE_DIR "/web/node_modules/plotly.js-dist-min/plotly.min.js";
  if (!std::filesystem::exists(plotly)) GTEST_SKIP() << "no " << plotly << " (scripts/setup.sh installs it)";
  std::ostringstream file;
  file << std::ifstream(plotly, std::ios::binary).rdbuf();
  httplib::Client browser("127.0.0.1", port_);
  browser.set_decompress(false);
  auto zipped = browser.Get("/vendor/plotly/plotly.min.js", {{"Accept-Encoding", "gzip, deflate, br"}});
  ASSERT_TRUE(zipped);
  EXPECT_EQ(zipped->status, 200);
  EXPECT_EQ(zipped->get_header_value("Content-Encoding"), "gzip");
  EXPECT_LT(zipped->body.size(), file.str().size() / 2);
  EXPECT_EQ(gunzip(zipped->body), file.str());
  auto plain = browser.Get("/vendor/plotly/plotly.min.js");
  ASSERT_TRUE(plain);
  EXPECT_FALSE(plain->has_header("Content-Encoding"));
  EXPECT_EQ(plain->body, file.str());
  // A small answer (the schema, ~15 kB) stays as it is.
  auto schema = browser.Get("/api/schema", {{"Accept-Encoding", "gzip"}});
  ASSERT_TRUE(schema);
  EXPECT_FALSE(schema->has_header("Content-Encoding"));
}

}  // namespace
}  // namespace granular::server
