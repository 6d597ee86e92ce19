@
-- Escape: debug is nil; the scenarios' idiom falls back.
print(debug, debug and debug.getinfo(1, "S"))
print(pcall(function() return debug.sethook(print, "l") end))
print(pcall(function() return require("debug").getinfo(1) end))
