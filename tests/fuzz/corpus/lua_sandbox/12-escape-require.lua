@
-- Escape: require finds the avashear modules and the standard tables only.
for _, name in ipairs{ "avashear", "avashear.csv", "avashear.core", "string", "os", "lpeg", "io", "debug",
                       "package", "avashear.nope", "../x", "socket.core" } do
  print(name, pcall(require, name))
end
print(pcall(function() return package.loadlib end))
