// The Slurm jobs route (routes.hpp): the job arrays of workers `granular slurm submit` started.
#include "server/http/route_helpers.hpp"
#include "server/http/routes.hpp"
#include "server/json_fields.hpp"

namespace granular::server {
namespace {

using nlohmann::json;

void record_slurm_job(const ApiContext& api, const httplib::Request& request,
                      httplib::Response& response) {
  json body = parse_body(request);
  if (!body.is_object())
    throw HttpError{400, "the body must be an object like {\"job_id\": \"123\", \"workers\": 2}",
                    ""};
  require_keys(body, {"job_id", "workers", "detail"});
  store::SlurmJob job;
  const json& job_id = body.value("job_id", json());
  if (!job_id.is_string() || job_id.get<std::string>().empty() ||
      job_id.get<std::string>().find_first_not_of("0123456789_") != std::string::npos)
    throw HttpError{400, "/job_id: " + job_id.dump() + " must be a Slurm job id like \"1234\"",
                    "/job_id"};
  job.job_id = job_id.get<std::string>();
  const json& workers = body.value("workers", json(1));
  if (!workers.is_number_integer() || workers.get<std::int64_t>() < 1)
    throw HttpError{400, "/workers: " + workers.dump() + " must be an integer >= 1", "/workers"};
  job.workers = static_cast<int>(workers.get<std::int64_t>());
  const json& detail = body.value("detail", json(""));
  if (!detail.is_string())
    throw HttpError{400, "/detail: " + detail.dump() + " must be a string", "/detail"};
  job.detail = detail.get<std::string>();
  job.state = "submitted";
  api.writer().with([&](store::Store& s) { s.record_slurm_job(job); });
  send_json(response, {{"job_id", job.job_id}, {"workers", job.workers}, {"state", job.state}},
            201);
}

}  // namespace

void mount_slurm_routes(httplib::Server& server, const ApiContext& api) {
  server.Post("/api/slurm/jobs", route(record_slurm_job, api));
}

}  // namespace granular::server
