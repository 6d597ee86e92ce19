H
-- Limits: an endless loop in a coroutine of the chunk.
local co = coroutine.wrap(function() while true do end end)
print(pcall(co))
print(pcall(co))
