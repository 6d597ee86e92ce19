A
-- Found by fuzz_lua_sandbox (LeakSanitizer): with the real metatable of a
-- profile, a chunk took its __gc away and the C arrays behind it leaked.
-- Fixed in src/cli/sandbox.c: getmetatable gives a copy of it.
getmetatable(p).__gc = nil
p = nil
collectgarbage()
