@
-- S1: ava.scenario.options with an argument that is not a string.
ava.scenario.options("fuzz", { angle = 18 }, 5)
