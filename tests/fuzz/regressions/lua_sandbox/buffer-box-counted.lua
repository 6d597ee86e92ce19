X
-- Found by fuzz_lua_sandbox: a luaL_Buffer box left by a memory error is
-- counted by the allocator (lauxlib allocates it directly) but not by Lua
-- until it is collected; the harness compared the two too early (fixed in
-- tests/fuzz: equal only after a full collection).
-- Limits: memory bombs against the smallest heap (2M), caught and retried.
local s = "x"
print(pcall(function() while true do s = s .. s end end), #s)
local t = {}
print(pcall(function() for i = 1, 1e9 do t[i] = i end end))
d = nil
print(pcall(string.rep, "x", 1e9), pcall(table.concat, { ("y"):rep(1e5) }, "", 1, 1))
print(collectgarbage("count") < 2048)
local big = {}
for i = 1, 1e9 do big[#big + 1] = ("z"):rep(1000) .. i end
