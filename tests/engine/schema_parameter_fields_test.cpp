// The parameter table drives validation, identity, checkpoint and the packing key: each of
// those must see every field, and the prepared packing must be refused by a run whose
// preparation differs in any field preparation reads.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <variant>

#include "engine/identity.hpp"
#include "engine/schema/parameter_fields.hpp"
#include "engine/schema/statistic_fields.hpp"
#include "engine/simulation.hpp"
#include "tests/engine/run_fixture.hpp"

namespace granular::engine {
namespace {

using testing::small_run;

// A value of the field that differs from `parameters`' and is still valid.
void nudge(const schema::ParameterField& field, RunParameters& parameters) {
  std::visit(
      [](auto* member) {
        using Value = std::remove_cvref_t<decltype(*member)>;
        if constexpr (std::is_same_v<Value, bool>)
          *member = !*member;
        else if constexpr (std::is_same_v<Value, double>)
          *member = *member * 0.96 + (*member == 0 ? 0.01 : 0.0);
        else
          *member = *member + 1;
      },
      field.member(parameters));
}

TEST(ParameterFields, NamesAndMembersAreUniqueAndTheDefaultsAreValid) {
  std::set<std::string> names;
  std::set<const void*> members;
  RunParameters p;
  for (const auto& field : schema::parameter_fields()) {
    EXPECT_TRUE(names.insert(std::string(field.name)).second) << field.name;
    const void* address = std::visit([](auto* member) { return static_cast<const void*>(member); }, field.member(p));
    EXPECT_TRUE(members.insert(address).second) << field.name;
    EXPECT_FALSE(field.help.empty()) << field.name;
    EXPECT_EQ(schema::find_parameter(field.name), &field);
  }
  EXPECT_NO_THROW(validate(RunParameters{}));
}

// The const accessor reads the very member the mutable one sets, of the same type.
TEST(ParameterFields, TheConstMemberIsTheMember) {
  RunParameters p;
  const RunParameters& read_only = p;
  for (const auto& field : schema::parameter_fields()) {
    const schema::ConstValueRef set =
        std::visit([](auto* member) -> schema::ConstValueRef { return member; }, field.member(p));
    EXPECT_EQ(set, field.const_member(read_only)) << field.name;
  }
}

TEST(ParameterFields, RangeRulesSpeakTheBounds) {
  EXPECT_EQ(schema::range_rule(*schema::find_parameter("S")),
            "must be in [1, 1e+07] (softer grains overlap by a diameter; stiffer ones cost too many steps)");
  EXPECT_EQ(schema::range_rule(*schema::find_parameter("rel_tol")), "must be in [0, 1) (0 runs to max_strain)");
  EXPECT_EQ(schema::range_rule(*schema::find_parameter("dt_fraction")),
            "must be in (0, 0.1] (at least 10 steps per contact)");
  RunParameters p;
  p.system.dt_fraction = 0.2;
  try {
    validate(p);
    FAIL() << "dt_fraction 0.2 accepted";
  } catch (const ParameterError& error) {
    EXPECT_EQ(error.field(), "dt_fraction");
    EXPECT_EQ(error.value(), "0.2");
  }
}

TEST(ParameterFields, TheIdentityTextOfTheDefaultsIsUnchanged) {
  // Run ids of one engine version must not move by accident: the table's order and names are the
  // identity (this text changes only with a new field or an engine version).
  const std::string expected =
      "S=1000;I=0.01;mu_p=0.4;grains=2000;height=50;polydispersity=0.2;restitution=0.5;kt_over_kn=0.5;seed=1;"
      "dt_fraction=0.02;bulk_margin=5;wall_mass_ratio=1;overlap_limit=0.5;transient_strain=2;"
      "max_transient_strain=25;min_strain=5;rel_tol=0.01;"
      "sample_strain=0.01;gamma_pdf=1;";
  const std::string text = canonical_text(RunParameters{});
  EXPECT_EQ(text.substr(text.find(';') + 1), expected);
}

TEST(ParameterFields, EveryIdentityFieldChangesTheIdAndMaxStrainDoesNot) {
  for (const auto& field : schema::parameter_fields()) {
    RunParameters p = small_run();
    nudge(field, p);
    if (field.identity)
      EXPECT_NE(run_identity(p), run_identity(small_run())) << field.name;
    else
      EXPECT_EQ(run_identity(p), run_identity(small_run())) << field.name;
    EXPECT_EQ(preparation_text(p) != preparation_text(small_run()), field.preparation) << field.name;
  }
}

TEST(ParameterFields, StoppingStatisticsEnterTheIdentityOnlyWhenSet) {
  // 0 (every statistic) is left out, so that runs stored before the field existed keep their ids
  RunParameters p = small_run();
  EXPECT_EQ(canonical_text(p).find("stopping_statistics"), std::string::npos);
  p.convergence.stopping_statistics = 1;  // μ only: another run, stopped on other grounds
  EXPECT_NE(canonical_text(p).find(";rel_tol=0.01;stopping_statistics=1;sample_strain"), std::string::npos) << canonical_text(p);
  EXPECT_NE(run_identity(p), run_identity(small_run()));
  p.convergence.stopping_statistics = 128;  // beyond the seven statistics
  EXPECT_THROW(validate(p), ParameterError);
}

TEST(ParameterFields, SignStopEntersTheIdentityOnlyWhenSet) {
  // none (0) is left out: every run stored before the field existed keeps its id
  RunParameters p = small_run();
  EXPECT_EQ(canonical_text(p).find("sign_stop"), std::string::npos);
  p.convergence.sign_stop = kSignStopDZBulk;
  EXPECT_NE(canonical_text(p).find(";sign_stop=1;"), std::string::npos) << canonical_text(p);
  EXPECT_NE(run_identity(p), run_identity(small_run()));
  p.convergence.sign_stop = 2;  // no third statistic
  EXPECT_THROW(validate(p), ParameterError);
}

TEST(ParameterFields, ACheckpointCarriesEveryField) {
  RunParameters p = small_run();
  for (const auto& field : schema::parameter_fields()) {
    // Tied to others by a rule:
    if (field.name == "max_strain" || field.name == "transient_strain" || field.name == "max_transient_strain") continue;
    nudge(field, p);
  }
  ASSERT_NO_THROW(validate(p));
  Simulation simulation(p);
  const Simulation restored = Simulation::restore(simulation.checkpoint());
  for (const auto& field : schema::parameter_fields())
    EXPECT_EQ(schema::value_of(field, restored.parameters()), schema::value_of(field, p)) << field.name;
}

// The bug this table fixed: preparation integrates with dt (dt_fraction) and the wall mass
// (wall_mass_ratio), so a packing made with other values must not be reused.
TEST(ParameterFields, APackingIsRefusedByARunWhosePreparationDiffersInAnyField) {
  Simulation maker(small_run());
  while (maker.prepared_packing().empty()) maker.advance(500);
  const std::vector<std::byte> packing = maker.prepared_packing();
  for (const auto& field : schema::parameter_fields()) {
    RunParameters p = small_run();
    nudge(field, p);
    if (field.preparation) {
      try {
        Simulation reuse(p, packing);
        ADD_FAILURE() << "a packing made with another " << field.name << " was accepted";
      } catch (const CheckpointError& error) {
        EXPECT_NE(std::string(error.what()).find(std::string(field.name)), std::string::npos) << error.what();
      } catch (const ParameterError&) {
        // the nudged value is not a valid run on its own: nothing to reuse
      }
    } else {
      try {
        Simulation reuse(p, packing);
      } catch (const ParameterError&) {
      }
    }
  }
}

TEST(StatisticFields, KeysAreUniqueAndEachNamesOneMember) {
  std::set<std::string> keys;
  for (const auto& field : schema::statistic_fields()) {
    EXPECT_TRUE(keys.insert(std::string(field.key)).second) << field.key;
    EXPECT_NE(field.estimate == nullptr, field.scalar == nullptr) << field.key;
    EXPECT_FALSE(field.meaning.empty()) << field.key;
  }
}

}  // namespace
}  // namespace granular::engine
