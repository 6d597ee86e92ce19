E
-- Prelude 5: a column run, its methods, and bad column options.
print(run, run:summary(), run:snapshot(-1), run:at_time(0.3), #run:snapshots())
print(run:write_csv("run.csv"))
print(pcall(ava.column, { slope = s, rheology = law, duration = 0, progress = false }))
print(pcall(ava.column, { slope = s, rheology = law, duration = 1, cells = 2, progress = false }))
print(pcall(ava.column, { slope = s, rheology = law, duration = 1, cells = 4, alpha = 1.5, progress = false }))
print(pcall(ava.column, { slope = s, rheology = law, duration = 1, cells = 4, basal = { friction = 0.2 }, progress = false }))
print(pcall(ava.column, { slope = s, rheology = law, duration = 0.2, cells = 4, progress = function(t, d) error("stop at " .. t) end }))
print(pcall(ava.column, { slope = s, rheology = law, duration = 0.2, cells = 5,
  initial = { u = function(z) return z end, rke = 10 }, rke_top = { value = 5 }, heat_base = { flux = 1 }, progress = false }))
