-- Fed to the REPL through a pipe by memcheck.sh: one line per input, as a
-- user types them.  Covers expressions, statements, multi-line input,
-- errors with tracebacks, help, and the main entry points of the kit.
1 + 1
s = ava.slope{ angle = 18, height = 2.4 }
s
law = ava.buser_bartelt{ friction = 0.2554, production_decay = 1.0737 }
rke = ava.rke.exponential{ mean = 700, depth = 0.24 }
p = ava.solve{ slope = s, rheology = law, rke = rke }
p.mean_velocity, p.plug_thickness
print(law)
angle = ava.calibrate_angle{ slope = s, rheology = law, rke = rke, mean_velocity = 5.4 }
angle
function twice(x)
  return 2 * x
end
twice(21)
ava.slope{ angel = 18 }
ava.slope{ angle = 95, height = 1 }
error("a deliberate error")
local t = {} for i = 1, 1000 do t[i] = string.rep("x", i) end
help "solve"
collectgarbage()
x = = 1
print("end of session")
