-- wrk script: GET a random tile path from $URLS (one path per line) on every request.
-- Each wrk thread has its own Lua state and seeds its own generator.
local paths = {}
for line in io.lines(os.getenv("URLS")) do
  paths[#paths + 1] = line
end
local counter = 0
function setup(thread)
  counter = counter + 1
  thread:set("seed", counter)
end
function init(args)
  math.randomseed(tonumber(seed) or 1)
end
function request()
  return wrk.format("GET", paths[math.random(#paths)])
end
