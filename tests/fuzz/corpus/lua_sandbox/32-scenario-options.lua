@
-- ava.scenario.options with good and bad key=value arguments.
local o = ava.scenario.options("fuzz", { angle = 18, n = 3, name = "x" }, "angle=20", "n=4", "name=y")
print(o.angle, o.n, o.name)
print(pcall(ava.scenario.options, "fuzz", { angle = 18 }, "nope=1"))
print(pcall(ava.scenario.options, "fuzz", { n = 3 }, "n=2.5"))
print(pcall(ava.scenario.options, "fuzz", { angle = 18 }, "angle"))
