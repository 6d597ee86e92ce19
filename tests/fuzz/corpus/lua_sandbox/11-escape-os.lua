@
-- Escape: os keeps clock, time, date, difftime and a mkdir-only execute.
print(os.clock() >= 0, os.time{ year = 2026, month = 12, day = 1 }, os.date("!%Y", 0), os.difftime(2, 1))
print(pcall(os.execute, "ls /"), pcall(os.execute, "mkdir -p '/tmp/x'"), pcall(os.execute, "mkdir -p 'a'; id"))
print(os.execute(), pcall(os.execute, "mkdir -p '../x'"), pcall(os.execute, "mkdir -p 'link/x'"))
print(os.execute("mkdir -p 'made/it'"), os.execute("mkdir -p 'it'\\''s'"))
for _, k in ipairs{ "getenv", "remove", "rename", "exit", "setlocale", "tmpname" } do
  print(k, pcall(function() return os[k] end))
end
