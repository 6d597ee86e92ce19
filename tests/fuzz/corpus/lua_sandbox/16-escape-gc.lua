@
-- Escape: collectgarbage keeps collect, count, step and isrunning only.
for _, opt in ipairs{ "collect", "count", "step", "isrunning", "stop", "restart", "incremental",
                      "generational", "setpause", "setstepmul", "nope" } do
  print(opt, pcall(collectgarbage, opt))
end
