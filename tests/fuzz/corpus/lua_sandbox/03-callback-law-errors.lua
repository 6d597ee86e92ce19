C
-- Prelude 3: Lua callbacks that fail in every way the binding must report.
local bad = {
  function() error("the law fails") end,
  function() return "not a number" end,
  function() return 0 / 0 end,
  function() return math.huge end,
  function(gdot) return -gdot end,
  function() error({ "a table" }) end,
}
for i, f in ipairs(bad) do
  local law = ava.custom_rheology{ stress = f }
  print(i, pcall(ava.solve, { slope = s, rheology = law, points = 4 }))
end
local r = ava.rke.fn(function(z) if z > 1 then error("R fails at " .. z) end return 1 end)
print(pcall(ava.solve, { slope = s, rheology = law, rke = r, points = 4 }))
print(pcall(ava.column, { slope = s, rheology = ava.custom_rheology(bad[1]), duration = 1, cells = 4, progress = false }))
-- last: an endless law stops the whole chunk at the instruction limit
ava.solve{ slope = s, rheology = ava.custom_rheology(function() while true do end end), points = 4 }
