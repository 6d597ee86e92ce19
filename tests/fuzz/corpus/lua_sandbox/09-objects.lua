B
-- Objects: fields, with, options, tostring and type of every kind.
local things = { s, p }
for _, l in ipairs(laws) do things[#things + 1] = l end
for _, r in ipairs(rkes) do things[#things + 1] = r end
for i, o in ipairs(things) do
  print(i, ava.type(o), tostring(o):sub(1, 40), pcall(function() return o:options() end))
  print(pcall(function() return o:with{} end), pcall(function() return o:with{ nope = 1 } end))
end
local q = ava.solve{ slope = s:with{ angle = 35 }, rheology = laws[2]:with{ cohesion = 100 }, rke = rkes[2], points = 7 }
for _, k in ipairs{ "z", "u", "shear_rate", "stress", "rke", "normal_stress", "mprime", "state", "branches",
                    "mean_velocity", "surface_velocity", "plug_thickness", "dissipation", "problem", "nope" } do
  print(k, pcall(function() return q[k] end))
end
print(q:summary(), ava.type(nil), ava.type({}), ava.type("x"), ava.version)
for k, v in pairs(q) do print(k, type(v)) end
