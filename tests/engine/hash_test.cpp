// The one hash (engine/hash.hpp): FNV-1a 64's published values, parts hashing as their
// concatenation, and the run id's hex form. Run ids and checkpoint checksums depend on it.
#include "engine/hash.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace granular::engine {
namespace {

static_assert(fnv1a("") == 0xcbf29ce484222325ull);  // the offset basis
static_assert(fnv1a("a") == 0xaf63dc4c8601ec8cull);
static_assert(fnv1a("foobar") == 0x85944171f73967e8ull);

TEST(Hash, BytesAndTextOfTheSameBytesHashAlike) {
  const std::vector<std::byte> bytes{std::byte{'f'}, std::byte{'o'}, std::byte{'o'},
                                     std::byte{'b'}, std::byte{'a'}, std::byte{'r'}};
  EXPECT_EQ(fnv1a(bytes), fnv1a("foobar"));
  EXPECT_EQ(fnv1a(std::vector<std::byte>{std::byte{0xff}}), fnv1a(std::string(1, '\xff')));
}

TEST(Hash, PartsHashAsTheirConcatenation) {
  EXPECT_EQ(Fnv1a().add("foo").add("").add("bar").value(), fnv1a("foobar"));
}

TEST(Hash, Hex16IsSixteenLowerCaseDigits) {
  EXPECT_EQ(hex16(fnv1a("foobar")), "85944171f73967e8");
  EXPECT_EQ(hex16(0), "0000000000000000");
  EXPECT_EQ(hex16(0xabcdefull), "0000000000abcdef");
}

}  // namespace
}  // namespace granular::engine
