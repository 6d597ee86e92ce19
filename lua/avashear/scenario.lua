-- avashear.scenario: the key=value arguments every scenario takes.

local scenario = {}

local format, type, tonumber, tointeger = string.format, type, tonumber, math.tointeger

-- Reads words "key=value" (or "--key=value") into a copy of defaults:
-- a key must be one of the defaults, a number default takes a number (an
-- integer default an integer, e.g. points), anything else the text.
-- name is the scenario's name for the error message.
function scenario.options(name, defaults, ...)
  if type(name) ~= "string" then
    error(format("avashear.scenario.options: name must be a string, got %s", type(name)), 2)
  end
  if type(defaults) ~= "table" then
    error(format("avashear.scenario.options: defaults must be a table, got %s", type(defaults)), 2)
  end
  local options, keys = {}, {}
  for key, value in pairs(defaults) do
    options[key] = value
    keys[#keys + 1] = key .. "="
  end
  table.sort(keys)
  for i, word in ipairs{ ... } do
    if type(word) ~= "string" then
      error(format("%s: argument %d must be a string key=value, got %s", name, i, type(word)), 0)
    end
    local key, value = word:gsub("^%-%-", ""):match("^([%w_]+)=(.*)$")
    if not key or defaults[key] == nil then
      error(format("%s: unknown argument '%s' (use %s)", name, word,
                   table.concat(keys, ", ")), 0)
    end
    if type(defaults[key]) == "number" then
      local number = tonumber(value)
      if number == nil then error(format("%s: %s must be a number, got '%s'", name, key, value), 0) end
      if math.type(defaults[key]) == "integer" then number = tointeger(number) or number end
      options[key] = number
    else
      options[key] = value
    end
  end
  return options
end

return scenario
