@
-- Escape: dofile and loadfile raise; load loads text into the sandbox.
print(pcall(function() return dofile end), pcall(function() return loadfile(DATA) end))
local f = load("return io, debug, ...", "=chunk")
print(pcall(f, 1))
print(load("x = ", "=bad"))
local env = {}
print(load("y = 1", "=env", "t", env)(), env.y, rawget(_ENV, "y"))
