H
-- Found by fuzz_lua_sandbox (a hang): the limit raised as an error inside
-- a C call ran the xpcall message handler with the hooks off, endlessly.
-- Fixed in src/cli/sandbox.c: in-process, it is raised as a memory error.
print(xpcall(error, function(m) while true do end end, "x"))
