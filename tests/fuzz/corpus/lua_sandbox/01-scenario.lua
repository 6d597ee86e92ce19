@
-- A scenario line (README): the paper's law under an exponential R.
local ava = require "avashear"
local slope = ava.slope{ angle = 18, height = 2.4 }
local law = ava.buser_bartelt{ friction = 0.2554, production_decay = 1.0737 }
local rke = ava.rke.exponential{ mean = 700, depth = 0.24 }
local p = ava.solve{ slope = slope, rheology = law, rke = rke, points = 21 }
print(law)
print(p.mean_velocity, p.plug_thickness, p:at(1.2))
local angle = ava.calibrate_angle{ slope = slope, rheology = law, rke = rke,
                                   mean_velocity = 5.4, points = 11 }
print(angle, ava.type(p), p:summary())
