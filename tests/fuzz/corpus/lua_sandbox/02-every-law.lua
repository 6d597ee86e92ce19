B
-- Prelude 2: every law under every R assumption, branches of the balance.
for i, law in ipairs(laws) do
  for j, r in ipairs(rkes) do
    local p, err = ava.solve{ slope = s, rheology = law, rke = r, points = 6,
                              policy = ({ "clip", "allow", "error" })[(i + j) % 3 + 1] }
    if p then print(i, j, p.mean_velocity, #p.branches, p.u[1], p.z[#p.z]) else print(i, j, err) end
  end
end
print(law:with{ viscosity = 10 }, law:options().viscosity, rke:options())
