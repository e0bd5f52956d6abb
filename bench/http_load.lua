-- wrk script for bench/http_load.sh: rotates GET requests over the paths in env PATHS
-- (space-separated), with "Authorization: Bearer $TOKEN" when TOKEN is set and
-- "If-None-Match: $IF_NONE_MATCH" when that is set (a client polling an unchanged answer).
local paths = {}
for p in string.gmatch(os.getenv("PATHS") or "/api/campaigns", "%S+") do paths[#paths + 1] = p end
local token = os.getenv("TOKEN") or ""
local if_none_match = os.getenv("IF_NONE_MATCH") or ""
local next_index = 0

function request()
  next_index = next_index % #paths + 1
  local headers = {}
  if token ~= "" then headers["Authorization"] = "Bearer " .. token end
  if if_none_match ~= "" then headers["If-None-Match"] = if_none_match end
  return wrk.format("GET", paths[next_index], headers)
end
