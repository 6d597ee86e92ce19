D
-- Prelude 4: fits with good and bad options, and a fit from the CSV in READ.
print(f, f.values.friction, f.errors.friction)
print(pcall(ava.fit, { data = data, slope = s, rheology = law, rke = rke,
  free = { "friction", "production_decay", "rke_level" }, bounds = { friction = { 0, 1 } } }))
print(pcall(ava.fit, { data = DATA, slope = ava.slope{ angle = 20, height = 1 }, rheology = law, free = { "viscosity" } }))
print(pcall(ava.fit, { data = { z = { 1, 2 }, u = { 1 } }, slope = s, rheology = law, free = { "friction" } }))
print(pcall(ava.fit, { data = data, slope = s, rheology = law, free = { "nope" } }))
print(pcall(ava.fit, { data = data, slope = s, rheology = law, free = { "friction" }, start = { friction = 2 }, bounds = { friction = { 0, 1 } } }))
print(pcall(ava.fit, { data = "missing.csv", slope = s, rheology = law, free = { "friction" } }))
