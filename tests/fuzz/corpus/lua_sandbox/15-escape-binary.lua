@
-- Escape: binary chunks (a string, a reader function) and string.dump.
print(load("\27Lua\84\0\25\147\13\10\26\10\4\8\8"))
local parts = { "\27Lua", "\84\0" }
print(load(function() return table.remove(parts, 1) end))
print(load("return 1", "=x", "b"))
print(pcall(function() return string.dump(print) end))
print(pcall(function() return ("").dump end))
