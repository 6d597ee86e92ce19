@
-- Escape: io is not available (reading it raises).
print(pcall(function() return io end))
print(pcall(function() return io.open("/etc/passwd") end))
print(pcall(function() return io.popen("id") end))
print(rawget(_G, "io"), rawget(_ENV, "io"))
