A
-- Escape: tampering with shared metatables and module tables.
local smt = getmetatable("")
local index = smt.__index
print(smt, pcall(function() smt.__index = { rep = function() return "x" end } end), ("a"):rep(3))
print(pcall(p.write_csv, p, "broken.csv"))
smt.__index = index
local mt = getmetatable(p)
print(type(mt), pcall(function() return mt.__name end))
print(pcall(function() return getmetatable(ava.csv) end))
local f = load("return ...")
print(pcall(setmetatable, p, {}), pcall(rawset, ava, "solve", nil), ava.solve ~= nil)
print(pcall(function() ava.csv.read = function() return "mine" end end), ava.csv.read("x"))
print(p:write_csv("after.csv"))
