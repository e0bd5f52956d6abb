-- wrk script for bench/http_load.sh: rotates GET requests over the paths in env PATHS
-- (space-separated), with "Authorization: Bearer $TOKEN" when TOKEN is set.
local paths = {}
for p in string.gmatch(os.getenv("PATHS") or "/api/campaigns", "%S+") do paths[#paths + 1] = p end
local token = os.getenv("TOKEN") or ""
local next_index = 0

function request()
  next_index = next_index % #paths + 1
  local headers = {}
  if token ~= "" then headers["Authorization"] = "Bearer " .. token end
  return wrk.format("GET", paths[next_index], headers)
end
