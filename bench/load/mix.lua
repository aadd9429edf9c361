-- wrk script for bench/load/run.sh: a mix of what a shared workbench sees, on the loopback.
--   cached predicts    the same few bodies again and again (answered from the result cache)
--   uncached predicts  varied parameters (constraints.max_curvature, states, scene): each a
--                      full generator run on a worker, so the bounded queue fills and the
--                      server answers the documented 503 + Retry-After when it is full
--   figures            SVG and small PNG renders, some cached, some with varied views
--   failure jobs       POST /api/failures with a few thresholds (started once, then reused;
--                      while one scan runs another is the documented 503 of
--                      limits.max_running_failure_jobs) and polls of /api/jobs/job-1, the job
--                      the runner starts before the load
--   static files       the page and its scripts, /api/health, /api/params, /api/scenes
-- PRIME_SCENES (comma separated scene ids) comes from the runner. Every response status is
-- counted per thread and summed in done(): 200 and 202 are expected, 503 is the documented
-- "busy" and 504 the documented answer past limits.request_time_s; anything else is an error.

local scenes = {}
for id in string.gmatch(os.getenv("PRIME_SCENES") or "", "[^,]+") do scenes[#scenes + 1] = id end
if #scenes == 0 then error("PRIME_SCENES is empty: run through bench/load/run.sh") end

local threads = {}
local counter = 0

function setup(thread)
  counter = counter + 1
  thread:set("thread_id", counter)
  threads[#threads + 1] = thread
end

statuses = {}  -- globals: done() reads them from each thread
kinds = {}
local json_headers = { ["Content-Type"] = "application/json" }

function init(args)
  math.randomseed(1000 + thread_id)
  statuses = {}
  kinds = {}
end

local function pick(list) return list[math.random(#list)] end

local function predict(scene, curvature, states)
  local body = string.format('{"scene": "%s", "states": "%s", "params": {"constraints.max_curvature": %.3f}}',
                             scene, states, curvature)
  return wrk.format("POST", "/api/predict", json_headers, body)
end

-- Weighted request kinds: {name, weight, builder}.
local mix = {
  { "predict_cached", 30, function() return predict(scenes[1 + math.random(0, math.min(2, #scenes - 1))], 0.3, "none") end },
  { "predict_varied", 15, function()
      -- 41 curvatures x scenes x 2 detail levels: more keys than the result cache holds,
      -- so the soak keeps evicting.
      return predict(pick(scenes), 0.2 + 0.005 * math.random(0, 40), pick({ "none", "feasible" })) end },
  { "figure_svg", 12, function()
      return wrk.format("GET", string.format("/api/figure.svg?scene=%s&size=800x600", pick(scenes))) end },
  { "figure_svg_view", 5, function()
      return wrk.format("GET", string.format("/api/figure.svg?scene=%s&size=640x480&mpp=%.2f", pick(scenes),
                                             0.1 + 0.05 * math.random(0, 10))) end },
  { "figure_png", 5, function()
      return wrk.format("GET", string.format("/api/figure.png?scene=%s&size=320x240&png-level=1", pick(scenes))) end },
  { "failures", 3, function()
      return wrk.format("POST", "/api/failures", json_headers,
                        string.format('{"metric": "oracleFDE", "threshold": %s}', pick({ "1", "2", "4" }))) end },
  { "job_poll", 5, function() return wrk.format("GET", "/api/jobs/job-1") end },
  { "static", 15, function() return wrk.format("GET", pick({ "/", "/app.js", "/style.css", "/scene_view.js", "/api.js" })) end },
  { "api_light", 10, function()
      return wrk.format("GET", pick({ "/api/health", "/api/params", "/api/scenes?limit=10" })) end },
}
local total_weight = 0
for _, m in ipairs(mix) do total_weight = total_weight + m[2] end

function request()
  local r = math.random(total_weight)
  for _, m in ipairs(mix) do
    r = r - m[2]
    if r <= 0 then
      kinds[m[1]] = (kinds[m[1]] or 0) + 1
      return m[3]()
    end
  end
end

function response(status, headers, body)
  statuses[status] = (statuses[status] or 0) + 1
end

function done(summary, latency, requests)
  local total_status, total_kind = {}, {}
  for _, thread in ipairs(threads) do
    for s, n in pairs(thread:get("statuses")) do total_status[s] = (total_status[s] or 0) + n end
    for k, n in pairs(thread:get("kinds")) do total_kind[k] = (total_kind[k] or 0) + n end
  end
  local unexpected = 0
  local lines = {}
  for s, n in pairs(total_status) do
    if s ~= 200 and s ~= 202 and s ~= 503 and s ~= 504 then unexpected = unexpected + n end
    lines[#lines + 1] = string.format("status %d %d", s, n)
  end
  table.sort(lines)
  io.write("== mix\n")
  for _, m in ipairs(mix) do io.write(string.format("kind %s %d\n", m[1], total_kind[m[1]] or 0)) end
  for _, l in ipairs(lines) do io.write(l .. "\n") end
  io.write(string.format("requests %d\n", summary.requests))
  io.write(string.format("socket_errors %d\n", summary.errors.connect + summary.errors.read + summary.errors.write +
                                               summary.errors.timeout))
  io.write(string.format("unexpected %d\n", unexpected))
  io.write(string.format("duration_s %.1f\n", summary.duration / 1e6))
  io.write(string.format("rps %.1f\n", summary.requests / (summary.duration / 1e6)))
  for _, p in ipairs({ 50, 90, 99, 99.9 }) do
    io.write(string.format("latency_p%s_ms %.2f\n", tostring(p), latency:percentile(p) / 1000))
  end
  io.write(string.format("latency_max_ms %.2f\n", latency.max / 1000))
end
