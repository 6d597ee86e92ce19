A
-- Before the fix: a Lua __gc put into the real metatable of a profile,
-- endless, ran with the hooks off (finalizers) and hung the harness.
getmetatable(p).__gc = function() while true do end end
p = nil
collectgarbage()
