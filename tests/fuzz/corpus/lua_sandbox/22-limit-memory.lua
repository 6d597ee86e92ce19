X
-- Limits: memory bombs against the smallest heap (2M), caught and retried.
local s = "x"
print(pcall(function() while true do s = s .. s end end), #s)
local t = {}
print(pcall(function() for i = 1, 1e9 do t[i] = i end end))
t = nil
print(pcall(string.rep, "x", 1e9), pcall(table.concat, { ("y"):rep(1e5) }, "", 1, 1))
print(collectgarbage("count") < 2048)
local big = {}
for i = 1, 1e9 do big[#big + 1] = ("z"):rep(1000) .. i end
