@
-- Every R assumption with odd but valid values, and its describe.
local sl = ava.slope{ angle = 32, height = 1.5 }
local law = ava.buser_bartelt{}
local list = {
  ava.rke.exponential{ base = 1000, depth = 0.1 },
  ava.rke.exponential{ mean = 1e-9, depth = 100 },
  ava.rke.linear{ base = 0, top = 800 },
  ava.rke.table{ z = { 0, 0.5, 0.50001, 1.5 }, value = { 0, 900, 0, 10 } },
  ava.rke.table{ z = { -1, 2 }, value = { 5, 5 } },
  ava.rke.constant{ value = 0 },
  ava.rke.balance{ alpha = 0.999, beta = 1e-3 },
  ava.rke.diffusive{ alpha = 0.2, beta = 2, diffusivity = 1e-4, cells = 8, base = { value = 100 }, top = { flux = -1 } },
  ava.rke.fn{ fn = function(z) return z < 0.7 and 300 or 0 end, label = "step" },
}
for i, r in ipairs(list) do
  local p, err = ava.solve{ slope = sl, rheology = law, rke = r, points = 6, policy = i % 2 == 0 and "allow" or "clip" }
  print(i, tostring(r):sub(1, 60), p and p.mean_velocity, p and #p.branches, err)
end
