// The worker protocol's messages (server/worker_protocol.hpp): each survives the trip through its
// JSON text with its keys as both sides spell them, and what a worker sends is checked as it is
// read, with the JSON pointer of what is wrong.
#include "server/worker_protocol.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "engine/identity.hpp"
#include "server/json_fields.hpp"
#include "server/run_parameters_json.hpp"

namespace granular::server {
namespace {

using nlohmann::json;

// Through the text a socket carries, as the other side reads it.
template <class Message>
Message round_trip(const Message& message) {
  return json::parse(json(message).dump()).get<Message>();
}

// The JSON pointer of the FieldError reading `text` as a Message throws, or "no error".
template <class Message>
std::string refused_at(const std::string& text) {
  try {
    json::parse(text).get<Message>();
  } catch (const FieldError& error) {
    return error.path();
  }
  return "no error";
}

TEST(WorkerProtocol, ALeaseGrantRoundTripsWithTheRunsParameters) {
  engine::RunParameters parameters;
  parameters.point.inertial_number = 0.0125;
  const LeaseGrant grant{"0123456789abcdef", 42, 3, 180, true, run_parameters_to_json(parameters)};
  const json text = grant;
  for (const char* key :
       {"run_id", "lease_id", "attempts", "lease_seconds", "has_checkpoint", "parameters"})
    EXPECT_TRUE(text.contains(key)) << key;
  const LeaseGrant back = round_trip(grant);
  EXPECT_EQ(back.run_id, grant.run_id);
  EXPECT_EQ(back.lease_id, 42);
  EXPECT_EQ(back.attempts, 3);
  EXPECT_EQ(back.lease_seconds, 180);
  EXPECT_TRUE(back.has_checkpoint);
  EXPECT_EQ(run_parameters_from_json(back.parameters).point.inertial_number, 0.0125);
}

// A refined run's stopping mode reaches a remote worker: the lease carries sign_stop by name.
TEST(WorkerProtocol, ALeaseGrantCarriesASignStopByName) {
  engine::RunParameters parameters;
  parameters.convergence.sign_stop = engine::kSignStopDZBulk;
  const json sent = run_parameters_to_json(parameters);
  EXPECT_EQ(sent["convergence"]["sign_stop"], "dZ_bulk") << sent;
  const engine::RunParameters back = run_parameters_from_json(sent);
  EXPECT_EQ(back.convergence.sign_stop, engine::kSignStopDZBulk);
  EXPECT_EQ(engine::run_identity(back), engine::run_identity(parameters));
}

TEST(WorkerProtocol, ALeaseGrantWithoutAKeyIsNotRead) {
  json text = LeaseGrant{"ab", 1, 0, 180, false, json::object()};
  text.erase("lease_id");
  EXPECT_THROW(text.get<LeaseGrant>(), json::exception);
}

TEST(WorkerProtocol, ALeaseRequestNamesItsWorkerOrLeavesItToTheServer) {
  EXPECT_EQ(json(LeaseRequest{"node-7"}).dump(), R"({"worker":"node-7"})");
  EXPECT_EQ(round_trip(LeaseRequest{"node-7"}).worker, "node-7");
  EXPECT_FALSE(round_trip(LeaseRequest{}).worker);
  // No body, another JSON value or a name that is not a string: the server names the worker.
  EXPECT_FALSE(json::parse("[1]").get<LeaseRequest>().worker);
  EXPECT_FALSE(json::parse(R"({"worker": 5})").get<LeaseRequest>().worker);
  EXPECT_EQ(refused_at<LeaseRequest>(R"({"wroker": "n"})"), "/wroker");
}

TEST(WorkerProtocol, ARenewalSaysContinue) {
  EXPECT_EQ(json(Renewal{"stored", false}).dump(), R"({"continue":false,"outcome":"stored"})");
  const Renewal back = round_trip(Renewal{"stale_lease", false});
  EXPECT_EQ(back.outcome, "stale_lease");
  EXPECT_FALSE(back.wanted);
  EXPECT_TRUE(round_trip(Renewal{"stored", true}).wanted);
  EXPECT_THROW(json::parse(R"({"outcome": "stored"})").get<Renewal>(), json::exception);
}

TEST(WorkerProtocol, AHeartbeatRoundTripsAndAMissingEstimateTravelsAsNull) {
  const Heartbeat back = round_trip(Heartbeat{0.25, 0.31, 0.01});
  EXPECT_EQ(back.strain, 0.25);
  EXPECT_EQ(back.mu, 0.31);
  EXPECT_EQ(back.mu_err, 0.01);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const json early = Heartbeat{0.1, nan, nan};
  EXPECT_TRUE(early.at("mu").is_null());
  EXPECT_TRUE(early.at("mu_err").is_null());
  const Heartbeat read = early.get<Heartbeat>();
  EXPECT_EQ(read.strain, 0.1);
  EXPECT_TRUE(std::isnan(read.mu));
  EXPECT_TRUE(std::isnan(read.mu_err));
  EXPECT_TRUE(std::isnan(json::object().get<Heartbeat>().strain));  // an empty body only renews
}

TEST(WorkerProtocol, AHeartbeatThatIsNotProgressIsRefusedAtItsKey) {
  EXPECT_EQ(refused_at<Heartbeat>(R"([0.1])"), "");
  EXPECT_EQ(refused_at<Heartbeat>(R"({"stain": 0.1})"), "/stain");
  EXPECT_EQ(refused_at<Heartbeat>(R"({"strain": "x"})"), "/strain");
  EXPECT_EQ(refused_at<Heartbeat>(R"({"strain": -0.1})"), "/strain");
  EXPECT_EQ(refused_at<Heartbeat>(R"({"mu": [0.3]})"), "/mu");
  EXPECT_EQ(refused_at<Heartbeat>(R"({"mu_err": -1})"), "/mu_err");
  // Held to the run: 1 % past its max_strain (the last step), no more.
  const auto max_strain = [] { return 0.6; };
  EXPECT_EQ(read_heartbeat(json{{"strain", 0.605}}, max_strain).strain, 0.605);
  try {
    read_heartbeat(json{{"strain", 0.7}}, max_strain);
    ADD_FAILURE() << "a strain past the run's max_strain was read";
  } catch (const FieldError& error) {
    EXPECT_EQ(error.path(), "/strain");
    EXPECT_STREQ(error.what(), "/strain: 0.7 must be in [0, the run's max_strain 0.6]");
  }
  // The run is asked for its max_strain only when the heartbeat carries a strain.
  bool asked = false;
  read_heartbeat(json{{"mu", 0.3}}, [&] { return asked = true, 0.6; });
  EXPECT_FALSE(asked);
}

TEST(WorkerProtocol, AProvenanceReportRoundTripsAndNeedsEveryKey) {
  const ProvenanceReport report{"started", "node-7", "v1.2-3-gabc", "-O3", 18446744073709551615ull};
  const ProvenanceReport back = round_trip(report);
  EXPECT_EQ(back.note, "started");
  EXPECT_EQ(back.host, "node-7");
  EXPECT_EQ(back.code_version, "v1.2-3-gabc");
  EXPECT_EQ(back.compiler_flags, "-O3");
  EXPECT_EQ(back.seed, report.seed);
  EXPECT_EQ(refused_at<ProvenanceReport>(R"({"note": "started"})"), "/host");
  EXPECT_EQ(refused_at<ProvenanceReport>(R"("text")"), "/note");
  json unsigned_seed = report;
  unsigned_seed["seed"] = -1;
  EXPECT_EQ(refused_at<ProvenanceReport>(unsigned_seed.dump()), "/seed");
  json typo = report;
  typo["sede"] = 2;
  EXPECT_EQ(refused_at<ProvenanceReport>(typo.dump()), "/sede");
}

TEST(WorkerProtocol, CpuSecondsAreOptionalAndANumberAtLeastZeroWhenGiven) {
  EXPECT_EQ(cpu_seconds_query(0), "");  // nothing measured: nothing sent, as an older worker
  EXPECT_EQ(cpu_seconds_query(std::nan("")), "");
  EXPECT_EQ(cpu_seconds_query(2.5), "&cpu_seconds=2.5");
  EXPECT_EQ(read_cpu_seconds(""), 0);  // an older worker's checkpoint or result
  EXPECT_EQ(read_cpu_seconds("2.5"), 2.5);
  EXPECT_EQ(read_cpu_seconds("0"), 0);
  for (const char* bad : {"-1", "nan", "inf", "1e400", "2.5s", "x"}) {
    try {
      read_cpu_seconds(bad);
      ADD_FAILURE() << bad << " was read";
    } catch (const FieldError& e) {
      EXPECT_EQ(e.path(), "cpu_seconds") << bad;
    }
  }
}

TEST(WorkerProtocol, AFailureReportCarriesItsMessageOrSaysWhere) {
  EXPECT_EQ(round_trip(FailureReport{"diverged at step 12"}).message, "diverged at step 12");
  EXPECT_EQ(json::object().get<FailureReport>().message, "failed on the worker");
  EXPECT_EQ(json::parse(R"({"message": 3})").get<FailureReport>().message, "failed on the worker");
  EXPECT_EQ(refused_at<FailureReport>(R"({"mesage": "x"})"), "/mesage");
}

}  // namespace
}  // namespace granular::server
