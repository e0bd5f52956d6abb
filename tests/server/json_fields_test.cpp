// The keys of a JSON object a client sent (server/json_fields.hpp): an unknown one is refused at
// its JSON pointer with the closest known key, or with the list of them.
#include "server/json_fields.hpp"

#include <gtest/gtest.h>

namespace granular::server {
namespace {

using nlohmann::json;

TEST(JsonFields, AnUnknownValueNamesTheClosestKnownOneOrListsThem) {
  EXPECT_EQ(unknown_value("wroker", {"worker"}),
            "\"wroker\" is not known (did you mean \"worker\"?)");
  EXPECT_EQ(unknown_value("xml", {"json", "csv"}), "\"xml\" is not known (known: json, csv)");
}

TEST(JsonFields, TheFirstUnknownKeyIsRefusedAtItsPointer) {
  EXPECT_NO_THROW(require_keys(json{{"max_strain", 5}}, {"max_strain"}));
  EXPECT_NO_THROW(require_keys(json::object(), {"max_strain"}));
  try {
    require_keys(json{{"max_strain", 5}, {"max_stran", 50}}, {"max_strain"});
    ADD_FAILURE() << "an unknown key was taken";
  } catch (const FieldError& error) {
    EXPECT_EQ(error.path(), "/max_stran");
    EXPECT_STREQ(error.what(),
                 "/max_stran: \"max_stran\" is not known (did you mean \"max_strain\"?)");
  }
}

}  // namespace
}  // namespace granular::server
